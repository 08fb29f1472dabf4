"""The stepping loop's schedule of slower outputs: on time, no bursts, robust to clock jumps."""

from seat_occupant_sim.ros.output_schedule import NS, OutputSchedule


def run(schedule, start_ns, stop_ns, step_ns):
    for now in range(start_ns, stop_ns, step_ns):
        schedule.run_due(now)


def test_each_output_runs_at_its_own_rate_on_the_callers_clock():
    calls = {'ratios': 0, 'diagnostics': 0}
    schedule = OutputSchedule()
    schedule.set('ratios', 0.1, lambda: calls.__setitem__('ratios', calls['ratios'] + 1))
    schedule.set('diagnostics', 1.0,
                 lambda: calls.__setitem__('diagnostics', calls['diagnostics'] + 1))
    run(schedule, 5 * NS, 15 * NS, NS // 1000)  # 10 s of 1 kHz ticks
    assert calls['ratios'] in (99, 100)
    assert calls['diagnostics'] in (9, 10)


def test_a_stall_does_not_burst_missed_calls():
    times = []
    schedule = OutputSchedule()
    schedule.set('ratios', 0.1, lambda: times.append(now[0]))
    now = [0]
    for t in [0, NS // 10, 2 * NS // 10, 3 * NS, 3 * NS + 1, 3 * NS + 2, 3 * NS + NS // 10]:
        now[0] = t
        schedule.run_due(t)
    assert times == [NS // 10, 2 * NS // 10, 3 * NS, 3 * NS + NS // 10]


def test_clock_going_back_reanchors_instead_of_waiting():
    calls = []
    schedule = OutputSchedule()
    schedule.set('comfort', 1.0, lambda: calls.append(1))
    run(schedule, 100 * NS, 103 * NS, NS // 100)
    before = len(calls)
    run(schedule, 0, 3 * NS, NS // 100)  # a replayed log restarted its /clock
    assert len(calls) - before >= 2


def test_a_zero_period_removes_and_a_new_period_retimes():
    calls = []
    schedule = OutputSchedule()
    schedule.set('log', 1.0, lambda: calls.append('a'))
    schedule.set('log', 0.0, lambda: calls.append('b'))
    assert schedule.names() == []
    schedule.set('log', 0.5, lambda: calls.append('c'))
    run(schedule, 0, 2 * NS + 1, NS // 100)
    assert calls == ['c'] * 4
