"""The numerical core must not import the middleware: import it with rclpy blocked."""
import subprocess
import sys

CORE = ['heli_plant.state', 'heli_plant.rotations', 'heli_plant.config', 'heli_plant.vehicle',
        'heli_plant.model', 'heli_slow_ctrl.law', 'heli_fast_ctrl.law', 'heli_traj.smoother',
        'heli_traj.scenario', 'heli_bringup.settings', 'heli_bringup.sim',
        'heli_bringup.metrics', 'heli_bringup.runs', 'heli_bringup.cli']


def test_core_imports_without_rclpy():
    code = ('import sys\n'
            'for name in ("rclpy", "rosidl_runtime_py", "rclpy.node"):\n'
            '    sys.modules[name] = None  # any import of it raises ImportError\n'
            f'import importlib\nfor m in {CORE!r}:\n    importlib.import_module(m)\n'
            'assert not any(k.startswith("rclpy") and sys.modules[k] is not None for k in sys.modules)\n'
            'print("ok")\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == 'ok'
