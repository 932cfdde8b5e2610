"""Strict reading of ``ros__parameters`` YAML files into typed values.

Every configuration file of the project has the ROS 2 parameter-file form::

    node_name:
      ros__parameters:
        key: value
        group:
          key: value

A :class:`Section` hands out typed values and remembers which keys were read;
:meth:`Section.done` then rejects any key that nobody asked for (a misspelled key
must never fall back silently to a default). Every error is a :class:`ConfigError`
whose message names the file and the dotted key.
"""
from __future__ import annotations

import math
import os
import re
import stat
from pathlib import Path
from typing import Any, Iterable

import yaml

CONFIG_ENV = 'HELI_CONFIG_DIR'


class ConfigError(ValueError):
    """A configuration value is missing, misspelled, of the wrong type or out of range."""


#: Largest configuration file read [bytes] (the biggest shipped one is a few kB).
MAX_FILE_BYTES = 1 << 20


class StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader made to read a scalar as ROS 2's parameter parser
    (rcl_yaml_param_parser) does, and strict about keys:

    - booleans: ``true``/``false``, ``yes``/``no``, ``on``/``off``, ``y``/``n`` in their
      lower, capitalised and upper forms;
    - integers: decimal, octal with a leading ``0`` (``010`` is 8) and hex ``0x``; no
      underscores, no ``0b``, no sexagesimal ``1:30`` (YAML 1.1's; strings for ROS);
    - floats: with a dot and/or an exponent (``1e3`` too, a string in YAML 1.1), ``.inf``
      and ``.nan``; no underscores;
    - a key is a name (a string: ``y:`` and ``on:`` are keys, not booleans);
    - a key given twice in one mapping is an error (PyYAML keeps the last silently).

    tests/ros/test_yaml_as_ros_reads_it.py compares this with rclpy's own parsing."""

    bool_values = dict(yaml.SafeLoader.bool_values, y=True, n=False)

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            if key_node.tag == 'tag:yaml.org,2002:merge':  # '<<': merged, may be overridden
                continue
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag in _SCALARS:
                key_node.tag = 'tag:yaml.org,2002:str'  # a key is a name, as for ROS (y, on)
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:
                continue  # the parent refuses an unhashable key with its own mark
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f'key {key!r} given twice (first on line {seen[key] + 1})',
                    key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_SCALARS = ('tag:yaml.org,2002:bool', 'tag:yaml.org,2002:int', 'tag:yaml.org,2002:float')
StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in _SCALARS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
StrictLoader.add_implicit_resolver(
    'tag:yaml.org,2002:bool',
    re.compile(r'^(?:y|Y|yes|Yes|YES|n|N|no|No|NO|true|True|TRUE|false|False|FALSE'
               r'|on|On|ON|off|Off|OFF)$'), list('yYnNtTfFoO'))
StrictLoader.add_implicit_resolver(
    'tag:yaml.org,2002:int',
    re.compile(r'^[-+]?(?:0|[1-9][0-9]*|0[0-7]+|0[xX][0-9a-fA-F]+)$'), list('-+0123456789'))


def _construct_int(loader, node):
    """An integer as ROS reads it (strtol, base 0): hex 0x/0X, octal with a leading 0."""
    text = loader.construct_scalar(node)
    sign, digits = (-1, text[1:]) if text[0] == '-' else (1, text.lstrip('+'))
    if digits[:2] in ('0x', '0X'):
        return sign * int(digits[2:], 16)
    return sign * int(digits, 8 if len(digits) > 1 and digits[0] == '0' else 10)


StrictLoader.add_constructor('tag:yaml.org,2002:int', _construct_int)
StrictLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^(?:[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?'
               r'|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$'), list('-+0123456789.'))


#: Most nodes a configuration file may expand to (aliases included): a few hundred bytes
#: of nested aliases (a "billion laughs") expand to more than memory holds.
MAX_EXPANDED_NODES = 100_000


def _check_expanded(path: str, data: Any) -> None:
    """ConfigError when ``data`` expands (aliases followed) to more than
    MAX_EXPANDED_NODES nodes or refers to itself (a recursive alias)."""
    count, stack = 0, [(data, ())]
    while stack:
        node, ancestors = stack.pop()
        count += 1
        if count > MAX_EXPANDED_NODES:
            raise ConfigError(f'{path}: expands to more than {MAX_EXPANDED_NODES} values '
                              '(nested aliases?)')
        if isinstance(node, (dict, list)):
            if id(node) in ancestors:
                raise ConfigError(f'{path}: a value that contains itself (a recursive alias)')
            inner = (*ancestors, id(node))
            children = node.values() if isinstance(node, dict) else node
            stack.extend((c, inner) for c in children)


def load_yaml(path: str | os.PathLike) -> Any:
    """Parse a YAML file (StrictLoader); a missing, unreadable, oversized, non-UTF-8 or
    malformed file is a one-line ConfigError naming it (and the line and column)."""
    path = os.fspath(path)
    try:
        size = os.path.getsize(path)
        if os.path.isdir(path):
            raise ConfigError(f'{path}: a directory, not a YAML file')
        if not stat.S_ISREG(os.stat(path).st_mode):  # a FIFO would block, a device not end
            raise ConfigError(f'{path}: not a regular file')
        if size > MAX_FILE_BYTES:
            raise ConfigError(f'{path}: {size} bytes, above the {MAX_FILE_BYTES} bytes a '
                              'configuration file may have')
        with open(path, encoding='utf-8') as f:
            data = yaml.load(f, Loader=StrictLoader)
        _check_expanded(path, data)
        return data
    except FileNotFoundError:
        raise ConfigError(f'{path}: file not found') from None
    except PermissionError:
        raise ConfigError(f'{path}: not readable (permission denied)') from None
    except IsADirectoryError:
        raise ConfigError(f'{path}: a directory, not a YAML file') from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f'{path}: not UTF-8 text (byte {exc.start}: {exc.reason})') from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f'{path}:{mark.line + 1}:{mark.column + 1}' if mark is not None else path
        raise ConfigError(f'{where}: not valid YAML: {exc.problem}') from None
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {" ".join(str(exc).split())}') from None
    except RecursionError:
        raise ConfigError(f'{path}: nested too deeply to be a configuration file') from None
    except OSError as exc:  # name too long, a symlink loop, an I/O error
        raise ConfigError(f'{path}: cannot be read: {exc.strerror or exc}') from None


#: The top-level keys a parameter file of the project may have: the graph's nodes and
#: ROS's wildcard (a typo in a node's name would otherwise be ignored by every node).
GRAPH_NODES = ('/**', 'heli_traj', 'heli_slow_ctrl', 'heli_fast_ctrl', 'heli_plant',
               'heli_nav', 'heli_view')


def check_top_level(path: str, data: Any) -> None:
    """ConfigError when a parameter file's mapping has a top-level key that is not one of
    GRAPH_NODES."""
    if isinstance(data, dict):
        stray = [k for k in data if k not in GRAPH_NODES]
        if stray:
            raise ConfigError(f'{path}: unknown top-level key {stray[0]!r} (a parameter file '
                              f'holds blocks of {", ".join(GRAPH_NODES)})')


def ros_parameters(path: str | os.PathLike, node_name: str) -> 'Section':
    """The ``node_name: ros__parameters:`` block of a parameter file, as a Section."""
    path = os.fspath(path)
    data = load_yaml(path)
    check_top_level(path, data)
    if not isinstance(data, dict) or node_name not in data:
        raise ConfigError(f'{path}: missing top-level key {node_name!r} '
                          f'(expected "{node_name}: ros__parameters: ...")')
    block = data[node_name]
    if not isinstance(block, dict) or 'ros__parameters' not in block:
        raise ConfigError(f'{path}: {node_name}: missing "ros__parameters"')
    extra = sorted(set(block) - {'ros__parameters'})
    if extra:
        raise ConfigError(f'{path}: {node_name}: unknown key {extra[0]!r}')
    params = block['ros__parameters']
    if not isinstance(params, dict):
        raise ConfigError(f'{path}: {node_name}.ros__parameters: expected a mapping')
    return Section(params, path, f'{node_name}.')


def config_dir() -> Path:
    """The configuration directory.

    Order: ``$HELI_CONFIG_DIR``; else ``share/heli_common/config`` under a prefix of
    ``$AMENT_PREFIX_PATH`` (a sourced colcon workspace); else the first ancestor of this
    file holding either an installed ``share/heli_common/config`` (pip install) or the
    source checkout's ``config/`` beside ``src/heli_common``. None found is an error.
    """
    env = os.environ.get(CONFIG_ENV)
    if env:
        p = Path(env)
        if not (p / 'heli.yaml').is_file():
            raise ConfigError(f'${CONFIG_ENV}={env}: no heli.yaml there')
        return p
    for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        installed = Path(prefix) / 'share' / 'heli_common' / 'config'
        if (installed / 'heli.yaml').is_file():
            return installed
    here = Path(__file__).resolve()
    for a in here.parents:
        installed = a / 'share' / 'heli_common' / 'config'
        if (installed / 'heli.yaml').is_file():
            return installed
        if (a / 'config' / 'heli.yaml').is_file() and (a / 'src' / 'heli_common').is_dir():
            return a / 'config'
    raise ConfigError(f'no configuration directory found above {here}; set ${CONFIG_ENV}')



def shared_parameters(path: str | os.PathLike) -> 'Section':
    """The ``/**: ros__parameters:`` block (parameters every node sees), as a Section."""
    return ros_parameters(path, '/**')


class Section:
    """Typed, checked access to one mapping of a configuration file."""

    def __init__(self, data: dict, source: str, prefix: str):
        self._data = data
        self._source = source
        self._prefix = prefix
        self._used: set[str] = set()

    # -- helpers -------------------------------------------------------------
    def where(self, key: str) -> str:
        """'file: dotted.key' for error messages."""
        return f'{self._source}: {self._prefix}{key}'

    def error(self, key: str, message: str) -> ConfigError:
        return ConfigError(f'{self.where(key)}: {message}')

    def has(self, key: str) -> bool:
        return key in self._data

    def keys(self) -> list[str]:
        return list(self._data)

    def _get(self, key: str) -> Any:
        if key not in self._data:
            raise self.error(key, 'missing key')
        self._used.add(key)
        return self._data[key]

    def done(self) -> None:
        """Reject keys that were never read (misspellings, leftovers)."""
        unknown = sorted(set(self._data) - self._used)
        if unknown:
            raise self.error(unknown[0], 'unknown key (misspelled?)')

    # -- typed getters ---------------------------------------------------------
    def number(self, key: str, *, lo: float | None = None, hi: float | None = None,
               lo_open: bool = False) -> float:
        """A finite float within [lo, hi] (or (lo, hi] with lo_open)."""
        return self._check_number(key, self._get(key), lo, hi, lo_open)

    def _check_number(self, key: str, value: Any, lo, hi, lo_open) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f'expected a number, got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f'expected a finite number, got {value!r}')
        if lo is not None and (value <= lo if lo_open else value < lo):
            raise self.error(key, f'must be {">" if lo_open else ">="} {lo}, got {value}')
        if hi is not None and value > hi:
            raise self.error(key, f'must be <= {hi}, got {value}')
        return value

    def numbers(self, key: str, *, length: int | None = None, lo: float | None = None,
                hi: float | None = None, lo_open: bool = False) -> tuple[float, ...]:
        """A list of finite floats, optionally of a given length."""
        value = self._get(key)
        if not isinstance(value, list) or not value:
            raise self.error(key, f'expected a non-empty list of numbers, got {value!r}')
        if length is not None and len(value) != length:
            raise self.error(key, f'expected {length} numbers, got {len(value)}')
        return tuple(self._check_number(f'{key}[{i}]', v, lo, hi, lo_open)
                     for i, v in enumerate(value))

    def integer(self, key: str, *, lo: int | None = None, hi: int | None = None) -> int:
        value = self._get(key)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f'expected an integer, got {value!r}')
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.error(key, f'must be within [{lo}, {hi}], got {value}')
        return value

    def text(self, key: str, *, choices: Iterable[str] | None = None) -> str:
        value = self._get(key)
        if not isinstance(value, str):
            raise self.error(key, f'expected a string, got {value!r}')
        if choices is not None and value not in choices:
            raise self.error(key, f'expected one of {sorted(choices)}, got {value!r}')
        return value

    def flag(self, key: str) -> bool:
        value = self._get(key)
        if not isinstance(value, bool):
            raise self.error(key, f'expected true or false, got {value!r}')
        return value

    def section(self, key: str) -> 'Section':
        value = self._get(key)
        if not isinstance(value, dict):
            raise self.error(key, f'expected a mapping, got {value!r}')
        return Section(value, self._source, f'{self._prefix}{key}.')


def named_file(kind: str, name_or_file: str, cdir: Path | None = None) -> Path:
    """A configuration file given by name (``<config>/<kind>s/NAME.yaml``, e.g. a scenario
    or a preset) or as a path to a .yaml file; a missing one is a ConfigError listing the
    known names."""
    name = str(name_or_file)
    if name.endswith(('.yaml', '.yml')):
        p = Path(name)
        if p.is_dir():
            raise ConfigError(f'{p}: a directory, not a {kind} file')
        if not p.exists():
            raise ConfigError(f'{p}: {kind} file not found')
        return p  # (load_yaml refuses what is not a regular file)
    cdir = config_dir() if cdir is None else Path(cdir)
    p = cdir / f'{kind}s' / f'{name}.yaml'
    if not p.is_file():
        known = sorted(q.stem for q in (cdir / f'{kind}s').glob('*.yaml'))
        raise ConfigError(f'unknown {kind} {name!r}; known: {", ".join(known)} (or a .yaml '
                          'file)')
    return p
