"""Tick planning: model time follows the clock, backlogs beyond the cap are dropped."""

import pytest

from seat_occupant_sim.ros.tick_planner import NS, TickPlanner


def test_substeps_follow_the_clock_even_when_ticks_come_late():
    planner = TickPlanner(dt=1e-4, max_catchup_s=0.05)
    planner.restart(origin_ns=5 * NS)
    model_time = 0.0
    for now_ms in (5, 10, 12, 25, 30):  # irregular ticks
        steps = planner.plan(5 * NS + now_ms * 1_000_000, model_time)
        model_time += steps * 1e-4
        assert model_time == pytest.approx(now_ms * 1e-3, abs=1e-4)
    assert planner.skipped_s == 0.0


def test_a_stall_longer_than_the_cap_is_dropped_and_counted():
    planner = TickPlanner(dt=1e-4, max_catchup_s=0.05)
    planner.restart(origin_ns=0)
    steps = planner.plan(NS, 0.0)  # one second behind
    assert steps == 500
    assert planner.skipped_s == pytest.approx(0.95)
    assert planner.capped_ticks == 1
    assert planner.stamp_ns(steps * 1e-4) == pytest.approx(NS, abs=1000)


def test_the_ticks_a_wake_up_left_to_its_last_are_no_backlog():
    """A wake-up's last tick steps its own period and the merged ones' on top of the cap:
    only what lies beyond them all is dropped."""
    planner = TickPlanner(dt=1e-4, max_catchup_s=0.05)
    planner.restart(origin_ns=0)
    assert planner.steps_to(2 * NS, 0.0) == 20_000                # uncapped, no side effect
    assert planner.plan(NS // 10, 0.0, merged_s=0.095) == 1000   # 9 ticks of 10 ms merged
    assert planner.skipped_s == 0.0 and planner.capped_ticks == 0
    assert planner.plan(NS, 0.1, merged_s=0.095) == 1450          # 0.9 s behind: capped
    assert planner.skipped_s == pytest.approx(0.9 - 0.145)
    assert planner.capped_ticks == 1


def test_a_clock_behind_model_time_plans_nothing():
    planner = TickPlanner(dt=1e-4, max_catchup_s=0.05)
    planner.restart(origin_ns=10 * NS)
    assert planner.plan(9 * NS, 0.0) == 0


def test_stamps_map_model_time_onto_the_clock():
    planner = TickPlanner(dt=1e-3, max_catchup_s=0.1)
    planner.restart(origin_ns=1_700_000_000 * NS)
    assert planner.stamp_ns(1.5) == 1_700_000_001 * NS + NS // 2
