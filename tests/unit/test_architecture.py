"""The layers of the tree, read from the code itself: which modules are ROS-free (they
import with rclpy and every message package blocked), that no import runs up a level,
that the packages depend on each other without a cycle, and that every package.xml
declares what its package imports."""
import ast
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / 'src'
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / 'package.xml').is_file())
#: The node packages: a ROS-free core (every module but node.py) and a node.
NODE_PACKAGES = ('heli_traj', 'heli_plant', 'heli_slow_ctrl', 'heli_fast_ctrl', 'heli_nav',
                 'heli_view')
ROS_FREE_PACKAGES = ('heli_common', 'heli_analysis')
#: Layers, bottom to top. The cores of the node packages sit above the shared
#: definitions; the ROS plumbing and the (ROS-free) analysis both sit above the cores and
#: must not use each other; the nodes use the plumbing; bring-up uses everything.
COMMON, CORE, PLUMBING, NODE, BRINGUP = range(5)
#: Third-party imports and the rosdep key a package.xml must declare for them.
ROSDEP = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
          'matplotlib': 'python3-matplotlib', 'mcap': 'python3-mcap',
          'rosbags': 'python3-rosbags', 'distributed': 'python3-distributed',
          'control': 'python3-control', 'rclpy': 'rclpy',
          'foxglove': 'python3-foxglove-sdk-pip', 'mcap_ros2': 'python3-mcap-ros2-support-pip',
          'rosidl_runtime_py': 'rosidl_runtime_py', 'websockets': 'python3-websockets',
          'mpl_toolkits': 'python3-matplotlib', 'std_srvs': 'std_srvs',
          'ruckig': 'python3-ruckig-pip', 'numba': 'python3-numba'}
STDLIB = set(sys.stdlib_module_names)


def _modules():
    """{module name: (package, path)} of every Python module under src/."""
    out = {}
    for pkg in PACKAGES:
        root = SRC / pkg / pkg
        for f in sorted(root.rglob('*.py')):  # sub-packages too
            parts = (pkg,) + f.relative_to(root).with_suffix('').parts
            name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
            out[name] = (pkg, f)
    return out


MODULES = _modules()


def layer(module: str) -> int:
    pkg = module.split('.')[0]
    if pkg == 'heli_common':
        return COMMON
    if pkg in NODE_PACKAGES:
        return NODE if module.endswith('.node') else CORE
    if pkg in ('heli_ros', 'heli_analysis'):
        return PLUMBING
    assert pkg == 'heli_bringup', module
    return BRINGUP


def ros_free(module: str) -> bool:
    pkg = module.split('.')[0]
    return pkg in ROS_FREE_PACKAGES or (pkg in NODE_PACKAGES and not module.endswith('.node'))


def imports(module: str) -> set[str]:
    """Every module an import statement of this module names (function-level imports
    included: a lazy import is a dependency too), relative ones made absolute."""
    pkg, path = MODULES[module]
    # the package a relative import starts from: the module's own package
    here = module if path.name == '__init__.py' else module.rsplit('.', 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = here.rsplit('.', node.level - 1)[0] if node.level > 1 else here
                base = anchor + ('.' + node.module if node.module else '')
                out.add(base)
                if node.module is None:  # from . import a, b
                    out.update(f'{anchor}.{a.name}' for a in node.names)
            elif node.module != '__future__':
                out.add(node.module)
                out.update(f'{node.module}.{a.name}' for a in node.names
                           if f'{node.module}.{a.name}' in MODULES)
    return out


def own_imports(module: str) -> set[str]:
    return {m for m in imports(module) if m in MODULES and m != module}


def test_importlib_is_not_used_to_hide_an_import():
    """A dynamic import would escape the checks below: none in src/ (the bag player's
    message classes come from the recorded type names, in bring-up, the top layer)."""
    for m, (pkg, path) in MODULES.items():
        if 'import_module(' in path.read_text():
            assert layer(m) == BRINGUP, f'{m} imports dynamically below bring-up'


def test_every_module_is_in_a_layer_and_the_layers_are_what_the_readme_says():
    assert set(PACKAGES) == {'heli_common', 'heli_traj', 'heli_plant', 'heli_slow_ctrl',
                             'heli_fast_ctrl', 'heli_nav', 'heli_view', 'heli_ros',
                             'heli_analysis', 'heli_bringup'}
    for m in MODULES:
        layer(m)


def test_no_import_runs_up_a_level():
    wrong = []
    for m in MODULES:
        for dep in own_imports(m):
            if layer(dep) > layer(m):
                wrong.append(f'{m} (layer {layer(m)}) imports {dep} (layer {layer(dep)})')
            elif (layer(dep) == layer(m) == PLUMBING
                  and dep.split('.')[0] != m.split('.')[0]):
                wrong.append(f'{m} imports {dep}: the ROS plumbing and the analysis must '
                             'not use each other')
    assert not wrong, '\n'.join(wrong)


def test_ros_free_modules_import_nothing_of_ros():
    for m in MODULES:
        if ros_free(m):
            bad = {d for d in imports(m) if d.split('.')[0] in ('rclpy', 'heli_ros')
                   or d.split('.')[0].endswith('_msgs')
                   or d.split('.')[0] in ('builtin_interfaces', 'rcl_interfaces')}
            assert not bad, f'{m} is ROS-free but imports {sorted(bad)}'


def test_package_dependencies_have_no_cycle():
    deps = {p: set() for p in PACKAGES}
    for m, (pkg, _) in MODULES.items():
        deps[pkg] |= {d.split('.')[0] for d in own_imports(m)} - {pkg}
    seen, stack = set(), []

    def visit(p):
        assert p not in stack, 'package cycle: ' + ' -> '.join(stack[stack.index(p):] + [p])
        if p in seen:
            return
        stack.append(p)
        for q in sorted(deps[p]):
            visit(q)
        stack.pop()
        seen.add(p)
    for p in PACKAGES:
        visit(p)


@pytest.mark.parametrize('pkg', PACKAGES)
def test_package_xml_declares_what_the_package_imports(pkg):
    root = ET.parse(SRC / pkg / 'package.xml').getroot()
    declared = {e.text for e in root if e.tag in ('depend', 'exec_depend')}
    needed = set()
    for m, (p, _) in MODULES.items():
        if p != pkg:
            continue
        for d in imports(m):
            top = d.split('.')[0]
            if top == pkg or top in STDLIB:
                continue
            if top.startswith('heli_') or top.endswith('_msgs') or top in (
                    'builtin_interfaces', 'rcl_interfaces'):
                needed.add(top)
            elif top in ROSDEP:
                needed.add(ROSDEP[top])
            else:
                needed.add(f'<{top}: no rosdep key known to this test>')
    assert needed <= declared, f'{pkg}/package.xml lacks {sorted(needed - declared)}'
    unused = declared - needed - {'python3-distributed'}  # (dask: optional, for a cluster)
    assert not unused, f'{pkg}/package.xml declares {sorted(unused)}, which it never imports'


def test_ros_free_modules_import_with_ros_blocked():
    """Import every ROS-free module (found above, not listed by hand) with rclpy, the
    rosidl runtime and every message package made unimportable."""
    names = sorted(m for m in MODULES if ros_free(m))
    code = f'''
import importlib, importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        top = name.split('.')[0]
        if (top in ('rclpy', 'rosidl_runtime_py', 'builtin_interfaces', 'rcl_interfaces')
                or top.endswith('_msgs') or top.startswith('rosidl')):
            raise ImportError('blocked: ' + name)
sys.meta_path.insert(0, Block())
for m in {names!r}:
    importlib.import_module(m)
print(len({names!r}))
'''
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout) == len(names) > 20
