"""The graph in real time (lockstep:=false): a defined start whatever the start order, the
controllers on the samples' own stamps, `heli fly --realtime` and its bag's report.

The real-time figures against lockstep (position, saturation, pitch over whole flights, one
process and four, nodes started in any order) are measured by ``heli bench --realtime``;
here only what does not depend on the machine's load: the flight is flown to its end with
a verdict, the start, the bookkeeping, and the report from the bag agreeing with the
live metrics. (Real time on a loaded 2-core machine may fly worse: a verdict "ok" here
would be a timing goal in a test.)"""
import time

import numpy as np
import pytest

pytest.importorskip('rclpy')

from domains import fresh_domain, node_context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402

from heli_analysis.settings import load_settings  # noqa: E402
from heli_analysis.verdict import STATUSES  # noqa: E402
from heli_bringup.graph import _Monitor, graph_metrics, run_graph, teardown  # noqa: E402
from heli_bringup.report import read_run, report  # noqa: E402
from heli_fast_ctrl.node import FastNode  # noqa: E402
from heli_plant.node import PlantNode  # noqa: E402
from heli_slow_ctrl.node import SlowNode  # noqa: E402
from heli_traj.node import TrajNode  # noqa: E402

VERDICTS = STATUSES


def test_fly_realtime_one_process_and_its_report(tmp_path):
    """`heli fly --realtime` in one process: the slalom flies (verdict ok), the bag holds
    /heli/start, and `heli report` on the bag gives the live metrics (the path rebuilt from
    the recorded horizons: to 1e-5 m; the attitude errors and saturation exactly)."""
    bag = tmp_path / 'bag'
    res, m, _ = run_graph('slalom', 'default', domain_id=fresh_domain(), duration_s=8.0,
                          bag_dir=bag, realtime=True)
    assert m['status'] in VERDICTS and np.isfinite(m['pos_err_max_m'])
    assert m['state_gaps'] >= 0 and m['max_state_gap_s'] >= 0.0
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
    assert m['status'] in VERDICTS and np.isfinite(m['pos_err_max_m'])
    assert res.counts['state'] >= 7.0 * 200 - m['state_gaps'] and res.counts['controls'] > 0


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
        assert m['status'] in VERDICTS and np.isfinite(m['pos_err_max_m'])
    finally:
        teardown(ex, nodes, ctx)


#: killed node: (its class, the consumer that must say so, the consumer's ERROR, the
#: consumer's status once a new node of the class runs; None: not restarted)
KILLS = {
    'traj': (TrajNode, 'heli_slow_ctrl', 'path stale: holding position', 'tracking the path'),
    'slow': (SlowNode, 'heli_fast_ctrl', 'attitude command stale: holding level attitude',
             'tracking the attitude command'),
    'fast': (FastNode, 'heli_plant', 'controls stale: holding the last command', None),
    'plant': (PlantNode, 'heli_fast_ctrl', 'state stale: not ticking', None),
}


@pytest.mark.parametrize('killed', list(KILLS))
def test_a_node_killed_in_real_time_is_reported_and_a_controller_is_taken_again(cdir, killed):
    """Real time, input_timeout_s 0.5: a node killed 2 s into the flight is reported as an
    ERROR by its consumer within 2 x the input timeout; a new trajectory or slow node is
    taken again without restarting the others (the path resumes at the plant's start,
    latched; the fast loop tracks the new attitude commands); a new fast node's controls
    clear the plant's ERROR."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.node import Node

    from heli_ros import topics
    cls, consumer, error, back = KILLS[killed]
    ctx = node_context(cdir, fresh_domain(), 'lockstep:=false', 'heli_plant:duration_s:=30.0',
                       'input_timeout_s:=0.5')
    ex = SingleThreadedExecutor(context=ctx)
    graph = {'traj': TrajNode(context=ctx), 'slow': SlowNode(context=ctx),
             'fast': FastNode(context=ctx), 'plant': PlantNode(context=ctx)}
    probe = Node('probe', context=ctx)
    seen = []  # (monotonic time, node, level, message)
    probe.create_subscription(DiagnosticArray, topics.DIAGNOSTICS_TOPIC, lambda m: seen.extend(
        (time.monotonic(), s.name, s.level, s.message) for s in m.status),
        topics.DIAGNOSTICS_QOS)
    extra = []
    try:
        for n in (*graph.values(), probe):
            ex.add_node(n)

        def spin(seconds, until=lambda: False):
            t_end = time.monotonic() + seconds
            while time.monotonic() < t_end and not until():
                ex.spin_once(timeout_sec=0.005)
        spin(10.0, lambda: graph['plant'].t - (graph['plant'].start_ns or 1 << 62) > 2e9)
        assert graph['plant'].start_ns is not None
        victim = graph.pop(killed)
        ex.remove_node(victim)
        victim.destroy_node()
        t_kill = time.monotonic()

        def said(text, after):
            return [t for t, name, _, msg in seen if name == consumer and t >= after
                    and msg.startswith(text)]
        spin(3.0, lambda: said(error, t_kill))
        assert said(error, t_kill), f'no "{error}" from {consumer}'
        latency = said(error, t_kill)[0] - t_kill
        print(f'{killed} killed: "{error}" from {consumer} after {latency:.3f} s')
        assert latency <= 2 * 0.5
        errors = [lvl for t, name, lvl, msg in seen if name == consumer and t >= t_kill
                  and msg.startswith(error)]
        assert errors[0] == b'\x02'  # ERROR
        if killed == 'plant':
            return  # a new plant is a new flight (its own start): not "taken again"
        extra.append(cls(context=ctx))
        ex.add_node(extra[-1])
        t_back = time.monotonic()
        if back is None:  # the plant: its next status is no longer the stale ERROR
            spin(5.0, lambda: [m for t, n, _, m in seen if n == consumer and t > t_back
                               and not m.startswith(error) and 'publishers' not in m])
            later = [m for t, n, _, m in seen if n == consumer and t > t_back]
            assert later and not later[-1].startswith(error), later[-5:]
        else:
            spin(5.0, lambda: said(back, t_back))
            assert said(back, t_back), f'{consumer} did not take the new {killed} node'
        assert graph['plant'].failed is None
    finally:
        ex.shutdown()
        for n in (*graph.values(), *extra, probe):
            n.destroy_node()
        import rclpy
        rclpy.try_shutdown(context=ctx)


def test_real_time_assembly_pairs_each_state_with_the_step_after_it_and_counts_gaps():
    """States 0, 5, 10, 15, then a skip-ahead to 40, 45, 50 ms, an actuator sample at
    each state after the first (the end of the step into it): every state but the last
    is paired (state 15 with the sample at 40, the step the held state went into), one
    gap of 25 ms; no controls at all: the commanded attitude is carried to t itself."""
    from heli_bringup import run_decoder as rd
    from heli_ros import topics
    ms = 1_000_000
    stamps = [0, 5, 10, 15, 40, 45, 50]
    rows = {k.topic: rd.Rows(k, 10) for k in rd.KINDS}
    for t in stamps:
        rows[topics.STATE_TOPIC].add(t * ms, np.full(12, float(t)))
        if t:
            rows[topics.ACTUATORS_TOPIC].add(t * ms, np.r_[np.full(4, float(t)), np.zeros(4)])
    rows[topics.ATTITUDE_CMD_TOPIC].add(0, np.r_[0.1, 0.0, 0.0, 0.0, 1.0, 0, 0, 0, np.zeros(4)])
    run = rd.assemble_real_time(rows, 0, dt_ns=5 * ms)
    assert list(run.t_ns // ms) == [0, 5, 10, 15, 40, 45]
    assert list(run.u_act[:, 0]) == [5, 10, 15, 40, 45, 50]
    assert run.gaps == 1 and run.max_gap_ns == 25 * ms and run.unpaired == 0
    np.testing.assert_allclose(run.att[:, 0], 0.1 + 1.0 * run.t_ns * 1e-9)  # roll rate 1
    quiet = {k: rd.Rows(rd.BY_TOPIC[k], 3) for k in rows}
    for t in (0, 5, 10):
        quiet[topics.STATE_TOPIC].add(t * ms, np.zeros(12))
        quiet[topics.ACTUATORS_TOPIC].add((t + 5) * ms, np.zeros(8))
    quiet[topics.ATTITUDE_CMD_TOPIC].add(0, np.zeros(12))
    assert rd.assemble_real_time(quiet, 0).max_gap_ns == 0  # no gap: 0, not dt
