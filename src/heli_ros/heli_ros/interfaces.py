"""Message definitions and type hashes, as rosbag2 and the Foxglove bridge need them.

The ``ros2msg`` definition of a type is its ``.msg`` text, then each dependency after a
line of 80 ``=`` and ``MSG: pkg/Type`` (what rosbag2 stores as the schema and what
Foxglove decodes CDR with). Its RIHS01 type hash is the sha256 of the type description
(the type's and every referenced type's fields, without default values, referenced types
sorted by name, as compact JSON: rosidl_generator_type_description's algorithm; it
reproduces every installed hash: tests/unit).

Both are read from ``share/<pkg>/msg/`` of the installed interface packages (the ROS wheels
ship the ``.msg`` and a ``.json`` with the type description and hash), found through
``$AMENT_PREFIX_PATH`` and the Python environment's prefix. One type the scene needs is
not installable from PyPI: ``tf2_msgs/msg/TFMessage`` (the /tf of every ROS viewer). Its
definition is one line (ros2/geometry2, ``tf2_msgs/msg/TFMessage.msg``), held here
(:data:`HELD`), and its hash is computed from the installed geometry_msgs types it refers
to. rclpy cannot publish a type without its generated Python class, so it goes into bags
and to the bridge as CDR written from its definition (heli_view), never onto the graph.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
from pathlib import Path

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
              'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SEPARATOR = '=' * 80
#: rosidl's field type id of a nested type in an unbounded sequence (NESTED_TYPE 1 +
#: UNBOUNDED_SEQUENCE offset 144; type_description_interfaces/msg/FieldType)
_NESTED_SEQUENCE = 145

#: Types held here: {'pkg/msg/Type': (.msg text, [(field, 'pkg/msg/Nested')]) } for the
#: hash, fields that are unbounded sequences of a nested type (the only kind used).
HELD = {
    'tf2_msgs/msg/TFMessage': ('geometry_msgs/TransformStamped[] transforms\n',
                               [('transforms', 'geometry_msgs/msg/TransformStamped')]),
}


class InterfaceError(RuntimeError):
    """A message definition or type hash cannot be found."""


def _share_dirs() -> list[Path]:
    dirs = [Path(p) / 'share'
            for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    dirs.append(Path(sys.prefix) / 'share')
    return dirs


def interface_file(pkg: str, name: str, ext: str) -> Path:
    """The installed ``share/<pkg>/msg/<name>.<ext>``."""
    for d in _share_dirs():
        f = d / pkg / 'msg' / f'{name}.{ext}'
        if f.is_file():
            return f
    raise InterfaceError(f'message definition {pkg}/msg/{name}.{ext} not found under '
                         f'{", ".join(map(str, _share_dirs()))}')


def _msg_text(pkg: str, name: str) -> str:
    held = HELD.get(f'{pkg}/msg/{name}')
    return held[0] if held else interface_file(pkg, name, 'msg').read_text()


def _dependencies(pkg: str, text: str) -> list[str]:
    """Complex field types of a .msg text, as 'pkg/Type', in order of appearance."""
    deps = []
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split(None, 1)
        typ = parts[0]
        if len(parts) > 1 and '=' in parts[1]:
            continue  # a constant: always a primitive
        base = typ.split('[', 1)[0].split('<=', 1)[0]
        if base in PRIMITIVES:
            continue
        deps.append(base if '/' in base else f'{pkg}/{base}')
    return deps


def message_definition(type_name: str) -> str:
    """The concatenated ros2msg definition of ``pkg/msg/Type``, as rosbag2 stores it."""
    pkg, _, name = type_name.split('/')
    text = _msg_text(pkg, name)
    out = [text.rstrip('\n')]
    seen, todo = set(), _dependencies(pkg, text)
    while todo:
        dep = todo.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dpkg, dname = dep.split('/')
        dtext = _msg_text(dpkg, dname)
        out.append(f'{SEPARATOR}\nMSG: {dep}\n{dtext.rstrip(chr(10))}')
        todo.extend(_dependencies(dpkg, dtext))
    return '\n'.join(out) + '\n'


def rihs01(description: dict) -> str:
    """The RIHS01 hash of a type description ({'type_description': ...,
    'referenced_type_descriptions': [...]}, as in the installed .json)."""
    def fields_only(td):
        return {'type_name': td['type_name'],
                'fields': [{'name': f['name'], 'type': f['type']} for f in td['fields']]}
    hashable = {'type_description': fields_only(description['type_description']),
                'referenced_type_descriptions': [
                    fields_only(r) for r in sorted(description['referenced_type_descriptions'],
                                                   key=lambda r: r['type_name'])]}
    text = json.dumps(hashable, ensure_ascii=True, allow_nan=False, indent=None,
                      separators=(', ', ': '), sort_keys=False)
    return 'RIHS01_' + hashlib.sha256(text.encode()).hexdigest()


def _installed_description(type_name: str) -> dict:
    pkg, _, name = type_name.split('/')
    return json.loads(interface_file(pkg, name, 'json').read_text())['type_description_msg']


def type_description(type_name: str) -> dict:
    """The type description of ``pkg/msg/Type``: the installed one, or built for a type
    in :data:`HELD` from the installed descriptions of the types it refers to."""
    if type_name not in HELD:
        return _installed_description(type_name)
    fields, refs = [], {}
    for field, nested in HELD[type_name][1]:
        fields.append({'name': field, 'type': {'type_id': _NESTED_SEQUENCE, 'capacity': 0,
                                               'string_capacity': 0,
                                               'nested_type_name': nested},
                       'default_value': ''})
        d = _installed_description(nested)
        for td in [d['type_description']] + d['referenced_type_descriptions']:
            refs[td['type_name']] = td
    return {'type_description': {'type_name': type_name, 'fields': fields},
            'referenced_type_descriptions': [refs[k] for k in sorted(refs)]}


def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of ``pkg/msg/Type`` (the installed .json's, or computed for a
    type held here)."""
    if type_name in HELD:
        return rihs01(type_description(type_name))
    pkg, _, name = type_name.split('/')
    data = json.loads(interface_file(pkg, name, 'json').read_text())
    for h in data['type_hashes']:
        if h['type_name'] == type_name:
            return h['hash_string']
    raise InterfaceError(f'no type hash for {type_name}')
