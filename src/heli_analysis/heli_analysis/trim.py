"""Trim tables of a vehicle file (``heli trim``): the plant's own trim of straight, level
flight against airspeed, as a table for reports and as the ``trim`` section a TMAN
mapping is expanded about (heli_common.tman, ``VehicleParams.trim``).
"""
from __future__ import annotations

import math
import os
from typing import Sequence

from heli_common.state import CONTROL_NAMES, PHI, THETA
from heli_common.tman import trim_level
from heli_common.units import KT_TO_MPS
from heli_common.vehicle import TRIM_KEYS
from heli_plant.model import load_plant_vehicle
from heli_plant.rotor import trim_report

#: Default speeds of ``heli trim`` [kt]: dense where the induced inflow changes fast, up to
#: 160 kt (the margins study flies 150 kt; the BO-105's never-exceed speed is near 145 kt).
TRIM_SPEEDS_KT = (0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 80.0, 100.0, 120.0, 140.0, 150.0,
                  160.0)


def trim_rows(vehicle_file: str | os.PathLike,
              speeds_kt: Sequence[float] = TRIM_SPEEDS_KT) -> list[dict]:
    """One row per airspeed [kt] of the plant model the file asks for (the rotor model's
    numerical trim, or the TMAN trim): ``speed_kt`` and the TRIM_KEYS [deg] (controls as
    deviations from the file's ``trim_deg``); the rotor model adds ``power_kW``; and
    ``beyond_travel``, the controls whose trim is outside their travel (a trim the
    aircraft cannot fly: the loader refuses such a schedule)."""
    vehicle, rotor = load_plant_vehicle(vehicle_file)
    rows = []
    for kt in speeds_kt:
        v = kt * KT_TO_MPS
        if rotor is not None:
            r = trim_report(rotor, v)
            att, u, extra = (r['pitch_deg'], r['roll_deg']), r['u_rad'], {
                'power_kW': float(r['power_kW'])}
        else:
            x, u = trim_level(vehicle, v)
            att, extra = (math.degrees(x[THETA]), math.degrees(x[PHI])), {}
        values = (*att, *(math.degrees(c) for c in u))
        beyond = [n for n, c, lo, hi in zip(CONTROL_NAMES, u, vehicle.u_min, vehicle.u_max)
                  if not lo < c < hi]
        rows.append({'speed_kt': float(kt), **{k: float(val) for (k, _), val
                                                in zip(TRIM_KEYS, values)}, **extra,
                     'beyond_travel': beyond})
    return rows


def trim_section(rows: list[dict], source: str, decimals: int = 2) -> str:
    """The YAML ``trim:`` section (indented for ``heli_plant.ros__parameters.vehicle``) of
    trim_rows, rounded to ``decimals`` of a degree."""
    def fmt(values):
        return '[' + ', '.join(f'{v:.{decimals}f}' for v in values) + ']'
    lines = ['      trim:', f'        speeds_kt: {fmt([r["speed_kt"] for r in rows])}']
    lines += [f'        {k}: {fmt([r[k] for r in rows])}' for k, _ in TRIM_KEYS]
    lines.append(f'        source: "{source}"')
    return '\n'.join(lines) + '\n'


def format_rows(rows: list[dict]) -> str:
    """trim_rows as a Markdown table."""
    keys = [k for k in rows[0] if k != 'beyond_travel']
    names = {'speed_kt': 'speed [kt]', 'pitch_deg': 'pitch [deg]', 'roll_deg': 'roll [deg]',
             'power_kW': 'power [kW]',
             **{TRIM_KEYS[2 + i][0]: f'{n} [deg]' for i, n in enumerate(CONTROL_NAMES)}}
    out = ['| ' + ' | '.join(names[k] for k in keys) + ' | within travel |',
           '|' + '---|' * (len(keys) + 1)]
    out += ['| ' + ' | '.join(f'{round(r[k], 2) + 0.0:.2f}' if k != 'speed_kt'
                              else f'{r[k]:g}' for k in keys)
            + f" | {'no: ' + ', '.join(r['beyond_travel']) if r['beyond_travel'] else 'yes'} |"
            for r in rows]
    return '\n'.join(out) + '\n'
