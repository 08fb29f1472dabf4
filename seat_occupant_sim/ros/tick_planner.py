"""How many fixed substeps each timer tick advances, from the clock, with a cap.

Counting substeps from the clock keeps model time locked to the clock even when
timer callbacks come late (a loaded machine stalls a process now and then); a fixed
number of substeps per tick would drift. The cap bounds the work of one tick:
a backlog beyond it is dropped (and counted) instead of being caught up, so a
stalled machine never spirals. No ROS import: the arithmetic is tested alone.
"""

import math

NS = 1_000_000_000


class TickPlanner:
    """Maps model time to clock time and plans each tick's substeps."""

    def __init__(self, dt: float, max_catchup_s: float) -> None:
        self.dt = dt
        self.max_catchup_s = max_catchup_s
        self.origin_ns = 0
        self.skipped_s = 0.0
        self.capped_ticks = 0

    def restart(self, origin_ns: int) -> None:
        """Model time 0 is clock time ``origin_ns`` from now on."""
        self.origin_ns = origin_ns
        self.skipped_s = 0.0
        self.capped_ticks = 0

    def stamp_ns(self, model_time: float) -> int:
        """Clock time (ns) of a model time (s)."""
        return self.origin_ns + round(model_time * NS)

    def steps_to(self, now_ns: int, model_time: float) -> int:
        """Substeps from ``model_time`` to ``now_ns``, uncapped; 0 if the clock is behind."""
        behind = (now_ns - self.origin_ns) / NS - model_time
        return max(0, math.floor(behind / self.dt + 1e-6))

    def plan(self, now_ns: int, model_time: float, merged_s: float = 0.0) -> int:
        """Substeps that bring ``model_time`` up to ``now_ns``; at most the cap, which a tick
        that also steps ``merged_s`` of ticks left to it (a wake-up's) has on top.

        A clock that went backwards (e.g. a replayed log restarted) gives 0.
        """
        steps = self.steps_to(now_ns, model_time)
        if steps <= 0:
            return 0
        cap = max(1, math.floor((self.max_catchup_s + merged_s) / self.dt + 1e-6))
        if steps > cap:
            dropped = steps - cap
            self.origin_ns += round(dropped * self.dt * NS)
            self.skipped_s += dropped * self.dt
            self.capped_ticks += 1
            steps = cap
        return steps
