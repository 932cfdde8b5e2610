"""The configuration loader reads each scalar as ROS 2's parameter parser does: the same
file given to rclpy with --params-file and to heli_common.config's loader gives the same
types and values (booleans of YAML 1.1's words and y/n, octal and hex integers, floats
in exponent form, underscores and sexagesimal as strings)."""
import math

import pytest
import yaml

rclpy = pytest.importorskip('rclpy')
from domains import fresh_domain  # noqa: E402

from heli_common.config import StrictLoader  # noqa: E402

SCALARS = ['1', '-3', '+5', '0', '010', '017', '08', '09.5', '0x1F', '0X10', '-0x10', '1.5',
           '1e3', '1e+3', '-2.5E-3', '1.0e3', '.5', '-.5', '1.', '0.', '.inf', '-.inf',
           '+.inf', '.Inf', '.nan', '1_000', '0b10', '0o17', '1:30', '1,5', '5e', 'e5',
           'True', 'true', 'TRUE', 'No', 'NO', 'no', 'Off', 'on', 'oN', 'Y', 'y', 'n', 'yes',
           'abc', '"1"', "'true'"]


def test_each_scalar_is_what_rclpy_reads(tmp_path):
    from rclpy.node import Node
    text = '/**:\n  ros__parameters:\n' + ''.join(
        f'    k{i}: {v}\n' for i, v in enumerate(SCALARS))
    text += '    y: 1\n    on: 2\n    010: 3\n'
    f = tmp_path / 'p.yaml'
    f.write_text(text)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['--ros-args', '--params-file', str(f)],
               domain_id=fresh_domain())
    try:
        node = Node('yaml_check', context=ctx,
                    automatically_declare_parameters_from_overrides=True)
        ours = yaml.load(text, Loader=StrictLoader)['/**']['ros__parameters']
        differ = []
        for i, v in enumerate(SCALARS):
            r, o = node.get_parameter(f'k{i}').value, ours[f'k{i}']
            same = type(r) is type(o) and (r == o or (isinstance(r, float)
                                                      and math.isnan(r) and math.isnan(o)))
            if not same:
                differ.append(f'{v}: rclpy {r!r}, ours {o!r}')
        for key in ('y', 'on', '010'):  # keys are names, not booleans or numbers
            if node.get_parameter(key).value != ours.get(key):
                differ.append(f'key {key}: rclpy {node.get_parameter(key).value!r}, ours '
                              f'{ours.get(key)!r}')
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    assert not differ, differ
