"""The stepping loop's schedule of slower outputs: on time, no bursts, robust to clock jumps;
the cadence it runs on is the offline engine's (one rule, per reading and per block)."""

import numpy as np

from seat_occupant_sim.cadence import Cadence
from seat_occupant_sim.ros.output_schedule import NS, OutputSchedule


def run(schedule, start_ns, stop_ns, step_ns):
    for now in range(start_ns, stop_ns, step_ns):
        for due in schedule.due(now):
            due.callback()


def test_each_output_runs_at_its_own_rate_on_the_callers_clock():
    calls = {'ratios': 0, 'diagnostics': 0}
    schedule = OutputSchedule()
    schedule.set('ratios', NS // 10, lambda: calls.__setitem__('ratios', calls['ratios'] + 1))
    schedule.set('diagnostics', NS,
                 lambda: calls.__setitem__('diagnostics', calls['diagnostics'] + 1))
    run(schedule, 5 * NS, 15 * NS, NS // 1000)  # 10 s of 1 kHz ticks
    assert calls['ratios'] in (99, 100)
    assert calls['diagnostics'] in (9, 10)


def test_a_stall_does_not_burst_missed_calls():
    times = []
    schedule = OutputSchedule()
    schedule.set('ratios', NS // 10, lambda: times.append(now[0]))
    now = [0]
    for t in [0, NS // 10, 2 * NS // 10, 3 * NS, 3 * NS + 1, 3 * NS + 2, 3 * NS + NS // 10]:
        now[0] = t
        for due in schedule.due(t):
            due.callback()
    assert times == [NS // 10, 2 * NS // 10, 3 * NS, 3 * NS + NS // 10]


def test_clock_going_back_reanchors_instead_of_waiting():
    calls = []
    schedule = OutputSchedule()
    schedule.set('comfort', NS, lambda: calls.append(1))
    run(schedule, 100 * NS, 103 * NS, NS // 100)
    before = len(calls)
    run(schedule, 0, 3 * NS, NS // 100)  # a replayed log restarted its /clock
    assert len(calls) - before >= 2


def test_a_zero_period_removes_and_a_new_period_retimes():
    calls = []
    schedule = OutputSchedule()
    schedule.set('log', NS, lambda: calls.append('a'))
    schedule.set('log', 0, lambda: calls.append('b'))
    assert schedule.names() == []
    schedule.set('log', NS // 2, lambda: calls.append('c'))
    run(schedule, 0, 2 * NS + 1, NS // 100)
    assert calls == ['c'] * 4


def test_the_live_and_the_block_cadence_give_the_same_outputs():
    """The node asks per tick, the engine per block: on one irregular clock with a stall and
    a restart, the same readings start a period."""
    rng = np.random.default_rng(2)
    clock = np.cumsum(rng.integers(100_000, 3_000_000, 4000))
    clock[2500:] += 3 * NS                                       # a stall
    clock = np.concatenate((clock, clock[:500] - clock[0]))     # the clock restarts
    live = Cadence(NS // 30)
    per_tick = [i for i, now in enumerate(clock.tolist()) if live.due(now)]
    block = Cadence(NS // 30)
    per_block, start = [], 0
    for size in rng.integers(1, 400, 100).tolist():
        part = clock[start:start + size]
        per_block += (start + block.starts(part)).tolist() if len(part) else []
        start += size
    assert per_tick == per_block and len(per_tick) > 100
