"""Rates counted in whole ticks: occupant/state's (state.rate_hz) and the stepping thread's
wake-ups (stepping.wake_rate_hz). No ROS import: the rules are tested alone.

Publishing the state is one DDS delivery a tick (docs/performance.md has what it costs at
each stepping rate), while a plot or a controller seldom needs the state at the stepping rate. The state
is decimated on its stamps (model time), by the output cadence every other output follows
(seat_occupant_sim.cadence), so the states are evenly spaced in model time whatever the
wall clock did. The rate must divide the stepping rate: otherwise the states would fall on
ticks unevenly spaced (a tick is the only time a state exists).

A wake-up of the stepping thread costs more than the tick it runs on this kind of machine
(docs/performance.md: the tick's code and data are cold again after a sleep), so a node
whose outputs need no lower latency may wake less often and run the ticks due since, one
after the other: the same ticks, states and outputs, leaving in a burst. A wake-up runs a
whole number of ticks, and the burst must fit the history of the state and seat-input
publishers (state_qos_depth: no message may be overwritten before a subscriber took it).
"""

from seat_occupant_sim import contract
from seat_occupant_sim.cadence import Cadence

EVERY_TICK = 0.0
"""state.rate_hz that publishes the state at every tick, stepping.wake_rate_hz that wakes
for every tick (the defaults)."""
RATIO_TOLERANCE = 1e-9
"""Relative distance from a whole number of ticks a period may be (float rates)."""


def ticks_per(rate_hz: float, publish_rate_hz: float) -> int | None:
    """Ticks in one period of ``rate_hz`` (1 for EVERY_TICK), or None if not a whole number."""
    if rate_hz == EVERY_TICK:
        return 1
    ticks = publish_rate_hz / rate_hz
    if ticks < 1.0 - RATIO_TOLERANCE or abs(ticks - round(ticks)) > RATIO_TOLERANCE * ticks:
        return None
    return round(ticks)


def state_rate_problem(state_rate_hz: float, publish_rate_hz: float) -> str | None:
    """Why state.rate_hz cannot go with publish_rate_hz, or None."""
    if ticks_per(state_rate_hz, publish_rate_hz) is None:
        return (f'state.rate_hz = {state_rate_hz:g} Hz must divide publish_rate_hz = '
                f'{publish_rate_hz:g} Hz (a state every whole number of ticks), or be 0 '
                '(every tick)')
    return None


def wake_rate_problem(wake_rate_hz: float, publish_rate_hz: float,
                      state_qos_depth: int) -> str | None:
    """Why stepping.wake_rate_hz cannot go with publish_rate_hz and state_qos_depth, or None."""
    ticks = ticks_per(wake_rate_hz, publish_rate_hz)
    if ticks is None:
        return (f'stepping.wake_rate_hz = {wake_rate_hz:g} Hz must divide publish_rate_hz = '
                f'{publish_rate_hz:g} Hz (whole ticks each wake-up), or be 0 (every tick)')
    if ticks > state_qos_depth:
        return (f'stepping.wake_rate_hz = {wake_rate_hz:g} Hz runs {ticks} ticks a wake-up, '
                f'more states at once than state_qos_depth = {state_qos_depth} holds; raise '
                f'state_qos_depth to {ticks} or wake at least at '
                f'{publish_rate_hz / state_qos_depth:g} Hz')
    return None


def state_cadence(state_rate_hz: float) -> Cadence | None:
    """The cadence of the states on their stamps; None: every tick."""
    return None if state_rate_hz == EVERY_TICK else Cadence(contract.period_ns(state_rate_hz))
