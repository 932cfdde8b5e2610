"""The graph in real time (lockstep:=false): a defined start whatever the start order, the
controllers on the samples' own stamps, `heli fly --realtime` and its bag's report.

The real-time figures against lockstep (position, saturation, pitch over whole flights, one
process and four, nodes started in any order) are measured by ``heli bench --realtime``;
here only what does not depend on the machine's load: the flight is flown, its verdict,
the start, and the report from the bag agreeing with the live metrics."""
import time

import numpy as np
import pytest

pytest.importorskip('rclpy')

from domains import fresh_domain, node_context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from heli_analysis.settings import load_settings  # noqa: E402
from heli_bringup.graph import _Monitor, graph_metrics, run_graph, teardown  # noqa: E402
from heli_bringup.report import read_run, report  # noqa: E402
from heli_fast_ctrl.node import FastNode  # noqa: E402
from heli_plant.node import PlantNode  # noqa: E402
from heli_slow_ctrl.node import SlowNode  # noqa: E402
from heli_traj.node import TrajNode  # noqa: E402


def test_fly_realtime_one_process_and_its_report(tmp_path):
    """`heli fly --realtime` in one process: the slalom flies (verdict ok), the bag holds
    /heli/start, and `heli report` on the bag gives the live metrics (the path rebuilt from
    the recorded horizons: to 1e-5 m; the attitude errors and saturation exactly)."""
    bag = tmp_path / 'bag'
    res, m, _ = run_graph('slalom', 'default', domain_id=fresh_domain(), duration_s=8.0,
                          bag_dir=bag, realtime=True)
    assert m['status'] == 'ok', m['status_reason']
    assert m['state_gaps'] >= 0 and m['max_state_gap_s'] >= 0.005 - 1e-12
    assert res.t[0] == 0.0 and res.t_final == pytest.approx(8.0, abs=1e-9)
    run = read_run(bag)
    assert run.start_ns > 0 and len(run.t) == len(res.t)
    r = report(bag, tmp_path / 'report')
    for k in ('pos_err_max_m', 'alt_err_max_m'):
        assert r[k] == pytest.approx(m[k], abs=1e-5)
    for k in ('roll_err_max_deg', 'pitch_err_max_deg', 'yaw_err_max_deg', 'saturated_fraction',
              'state_gaps'):
        assert r[k] == m[k]
    assert (tmp_path / 'report' / 'report.md').is_file()


def test_fly_realtime_four_processes():
    res, m, _ = run_graph('slalom', 'default', domain_id=fresh_domain(), duration_s=7.0,
                          processes=True, realtime=True)
    assert m['status'] == 'ok', m['status_reason']
    assert res.counts['state'] >= 7.0 * 200 and res.counts['controls'] > 0


def test_nodes_started_one_by_one_in_reverse_order_fly_from_a_defined_start(cdir):
    """The README's `ros2 run` one node at a time, plant first and trajectory last, with
    pauses: the plant waits for the graph, the path starts with it (before, the path
    started at the trajectory node's first tick and the plant long before: 145 m)."""
    ctx = node_context(cdir, fresh_domain(), 'lockstep:=false', 'heli_plant:duration_s:=8.0',
                       'heli_plant:wait_subscribers:=3')
    settings = load_settings('slalom', 'default').with_duration(8.0)
    ex = SingleThreadedExecutor(context=ctx)
    nodes = []
    try:
        monitor = _Monitor(ctx, None, settings, wait_for={}, realtime=True)
        nodes.append(monitor.node)
        ex.add_node(monitor.node)
        for cls in (PlantNode, FastNode, SlowNode, TrajNode):
            nodes.append(cls(context=ctx))
            ex.add_node(nodes[-1])
            t_end = time.monotonic() + 0.7
            while time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.01)
        plant = nodes[1]
        last_node_ns = nodes[-1].get_clock().now().nanoseconds - 700_000_000
        t_end = time.monotonic() + 30.0
        while not monitor.complete() and time.monotonic() < t_end:
            ex.spin_once(timeout_sec=0.01)
        assert monitor.complete() and plant.failed is None
        assert plant.start_ns >= last_node_ns  # not before the trajectory node existed
        assert nodes[-1].origin_ns == plant.start_ns == monitor.start_ns
        m = graph_metrics(monitor.result(settings, 8.0), settings, realtime=True)
        assert m['status'] == 'ok', m['status_reason']
        assert np.isfinite(m['pos_err_max_m'])
    finally:
        teardown(ex, nodes, ctx)
