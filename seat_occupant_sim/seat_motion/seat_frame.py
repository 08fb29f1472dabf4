"""Raw accelerometer readings (sensor x, y, z) to seat motion: fore-aft, lateral, vertical.

One rule, live and offline. The seat vertical ``up`` is a unit vector in sensor axes:

- a signed axis (``x y z -x -y -z``): that axis;
- ``auto``: the direction of gravity the accelerometer itself reads. An accelerometer at rest
  reads +g upwards (REP 145), so the mean reading over the first GRAVITY_WINDOW_S seconds of
  accepted samples points up; from then on it is fixed. Until the window is full the mean
  so far is used (each sample is projected on the mean including itself), so the rule is
  causal and a log replayed gives what the node gave. At the end of the window the estimate
  is checked: its magnitude within GRAVITY_TOLERANCE of g and the two halves of the window
  agreeing within GRAVITY_STEADY_DEG. If not (a gravity-free topic, a log that starts
  moving), ``failure`` says why and which option to set, and no seat motion comes out.
  The window is judged only when samples cover it: a gap longer than max_gap_s (the
  input's stale timeout) inside it starts the window again at the sample after the gap,
  since a fragment (a few samples of a ride, then silence) says nothing about gravity and a
  failure is final. A window covered up to within max_gap_s of its end is judged as is.

Vertical seat acceleration = reading·up − g (g only with remove_gravity). The horizontal axes
are levelled: fore-aft is the forward sensor axis with its ``up`` part removed, lateral
completes a right-handed frame (lateral = up × fore-aft). A tilted or upside-down sensor
then gives the seat's motion with no setting.
"""

from __future__ import annotations

import math

import numpy as np

from seat_occupant_sim import contract

_UNIT = {'x': 0, 'y': 1, 'z': 2}


def signed_axis(name: str) -> np.ndarray:
    """The unit vector of 'x', '-z', ... in sensor axes."""
    if name not in contract.SIGNED_AXES:
        raise ValueError(f'axis must be one of {", ".join(contract.SIGNED_AXES)}, got {name!r}')
    vector = np.zeros(3)
    vector[_UNIT[name[-1]]] = -1.0 if name.startswith('-') else 1.0
    return vector


class SeatFrame:
    """Turns (n, 3) sensor readings into (n, 3) seat motion (fore-aft, lateral, vertical).

    Args:
        vertical: 'auto' or a signed axis (contract.VERTICAL_AXES).
        forward: signed sensor axis taken as fore-aft once levelled.
        remove_gravity: subtract gravity_m_s2 from the vertical.
        gravity_m_s2: the g subtracted (and, for auto, the magnitude expected).
        window_s: auto: how long the gravity direction is averaged.
        max_gap_s: auto: a longer gap between samples inside the window restarts it (the
            input's stale timeout, so the window restarts when the input went stale).
    """

    def __init__(self, vertical: str = contract.DEFAULT_VERTICAL_AXIS,
                 forward: str = contract.DEFAULT_FORWARD_AXIS,
                 remove_gravity: bool = contract.DEFAULT_REMOVE_GRAVITY,
                 gravity_m_s2: float = contract.GRAVITY_M_S2,
                 window_s: float = contract.GRAVITY_WINDOW_S,
                 max_gap_s: float = contract.STALE_TIMEOUT_S) -> None:
        if vertical not in contract.VERTICAL_AXES:
            raise ValueError(f'vertical axis must be one of {", ".join(contract.VERTICAL_AXES)}'
                             f', got {vertical!r}')
        self.requested = vertical
        if vertical == 'auto' and not remove_gravity:
            vertical = 'z'            # gravity-free readings carry no direction to find
        self.vertical = vertical
        self.forward_axis = signed_axis(forward)
        self.forward = forward
        self.remove_gravity = bool(remove_gravity)
        self.gravity = float(gravity_m_s2)
        self.window_ns = int(window_s * 1e9)
        self.max_gap_ns = int(max_gap_s * 1e9)
        self.reset()

    @property
    def automatic(self) -> bool:
        return self.vertical == 'auto'

    def reset(self) -> None:
        """Forget the gravity estimate (a new ride)."""
        self.failure: str | None = None
        self.notice: str | None = None        # set axis: the first readings' gravity check
        self.restarts = 0
        self._begin_window(None)
        self.settled = not self.automatic
        self._rows = None
        self.up = None if self.automatic else signed_axis(self.vertical)
        self._axes = None if self.automatic else self._levelled(self.up)

    def _begin_window(self, start_ns: int | None) -> None:
        self._start_ns = start_ns
        self._last_ns = start_ns                 # the newest sample in the window
        self._sums = np.zeros((2, 3))            # first and second half of the window
        self._counts = np.zeros(2)

    def _window_broken(self, t_ns: int) -> bool:
        """True if the gap before a sample at t_ns leaves more than max_gap_s of the window
        without samples (then the window starts again at t_ns)."""
        last = self._last_ns
        return (t_ns - last > self.max_gap_ns
                and self._start_ns + self.window_ns - last > self.max_gap_ns)

    def _start_or_restart(self, t_ns: int) -> None:
        """Open the window at the first sample, or again after a gap that broke it."""
        if self._start_ns is None:
            self._begin_window(t_ns)
        elif self._window_broken(t_ns):
            self.restarts += 1
            self._begin_window(t_ns)

    def _levelled(self, up: np.ndarray) -> np.ndarray | None:
        """Rows fore-aft, lateral, up; None (and failure set) if forward is vertical."""
        fore = self.forward_axis - np.dot(self.forward_axis, up) * up
        norm = float(np.linalg.norm(fore))
        if norm < 0.1:
            self.failure = (f'the forward axis {self.forward} is (nearly) vertical; choose '
                            'another forward axis')
            return None
        fore /= norm
        return np.vstack((fore, np.cross(up, fore), up))

    def transform_one(self, t_ns: int, x: float, y: float,
                      z: float) -> tuple[float, float, float] | None:
        """transform for one reading in plain floats (the node's per-message path: numpy on
        one row costs ~10 times more); the same arithmetic as the array form."""
        if self.failure is not None:
            return None
        if not self.settled:
            self._start_or_restart(int(t_ns))
            since = int(t_ns) - self._start_ns
            if since < self.window_ns:
                self._last_ns = int(t_ns)
                return self._running_one(since, x, y, z)
            self._settle()
            if self.failure is not None:
                return None
        if self._rows is None:
            self._rows = tuple(tuple(row) for row in self._axes.tolist())
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = self._rows
        vertical = c0 * x + c1 * y + c2 * z
        if self.remove_gravity:
            vertical -= self.gravity
        return a0 * x + a1 * y + a2 * z, b0 * x + b1 * y + b2 * z, vertical

    def _running_one(self, since_ns: int, x: float, y: float,
                     z: float) -> tuple[float, float, float]:
        """One reading while the window fills, on the running mean up to itself."""
        part = 1 if since_ns >= self.window_ns // 2 else 0
        self._sums[part] += (x, y, z)
        self._counts[part] += 1
        ux, uy, uz = (self._sums[0] + self._sums[1]).tolist()
        norm = max(math.sqrt(ux * ux + uy * uy + uz * uz), 1e-12)
        ux, uy, uz = ux / norm, uy / norm, uz / norm
        fx, fy, fz = self.forward_axis.tolist()
        along = fx * ux + fy * uy + fz * uz
        fx, fy, fz = fx - along * ux, fy - along * uy, fz - along * uz
        norm = max(math.sqrt(fx * fx + fy * fy + fz * fz), 1e-12)
        fx, fy, fz = fx / norm, fy / norm, fz / norm
        lx, ly, lz = uy * fz - uz * fy, uz * fx - ux * fz, ux * fy - uy * fx
        vertical = ux * x + uy * y + uz * z
        if self.remove_gravity:
            vertical -= self.gravity
        return fx * x + fy * y + fz * z, lx * x + ly * y + lz * z, vertical

    def transform(self, t_ns: np.ndarray, xyz: np.ndarray) -> np.ndarray | None:
        """Seat motion (n, 3) of readings (n, 3) stamped t_ns, or None once auto has failed."""
        xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
        if self.failure is not None:
            return None
        if self.settled:
            seat = xyz @ self._axes.T
            if self.notice is None and not self.automatic and len(seat):
                self.notice = self._gravity_notice(float(np.mean(seat[:, 2])))
        else:
            seat = self._estimate(np.asarray(t_ns, dtype=np.int64).reshape(-1), xyz)
            if seat is None:
                return None
        if self.remove_gravity:
            seat[:, 2] -= self.gravity
        return seat

    def _gravity_notice(self, mean_vertical: float) -> str:
        """With a set axis, what the first readings say of gravity (empty if they agree)."""
        g = self.gravity
        if self.remove_gravity and abs(mean_vertical) < 0.5 * g:
            return (f'the vertical readings average {mean_vertical:.3g} m/s^2 before gravity '
                    'removal: the input seems gravity-free already (keep gravity: '
                    '--keep-gravity, input.remove_gravity: false)')
        if not self.remove_gravity and abs(mean_vertical - g) < 0.25 * g:
            return (f'the vertical readings average {mean_vertical:.3g} m/s^2: the input seems '
                    'to include gravity (remove it: drop --keep-gravity, or vertical auto)')
        return ''

    def _estimate(self, t_ns: np.ndarray, xyz: np.ndarray) -> np.ndarray | None:
        """Auto while the window fills: each sample on the running mean up to itself; the
        window restarts at a gap that breaks it, as in transform_one."""
        seat = np.empty_like(xyz)
        i = 0
        while i < len(t_ns):
            self._start_or_restart(int(t_ns[i]))
            t = t_ns[i:]
            end_ns = self._start_ns + self.window_ns
            previous = np.concatenate(([self._last_ns], t[:-1]))
            broken = (t - previous > self.max_gap_ns) & (end_ns - previous > self.max_gap_ns)
            ends = np.flatnonzero((t >= end_ns) | broken)
            count = int(ends[0]) if ends.size else len(t)  # this window's samples
            if count:
                rows = slice(i, i + count)
                total = self._sums.sum(axis=0) + np.cumsum(xyz[rows], axis=0)
                up = total / np.linalg.norm(total, axis=1, keepdims=True).clip(1e-12)
                seat[rows] = self._project_running(xyz[rows], up)
                half = (t[:count] - self._start_ns) >= self.window_ns // 2
                for part in (0, 1):
                    mask = half if part else ~half
                    self._sums[part] += xyz[rows][mask].sum(axis=0)
                    self._counts[part] += np.count_nonzero(mask)
                self._last_ns = int(t[count - 1])
                i += count
            if i < len(t_ns) and not broken[count]:     # the window is full: judge it
                self._settle()
                if self.failure is not None:
                    return None
                seat[i:] = xyz[i:] @ self._axes.T
                break
        return seat

    def _fallback_forward(self, up: np.ndarray) -> np.ndarray:
        """Per-row levelled forward direction (rows of up)."""
        fore = self.forward_axis - (up @ self.forward_axis)[:, None] * up
        return fore / np.linalg.norm(fore, axis=1, keepdims=True).clip(1e-12)

    def _project_running(self, xyz: np.ndarray, up: np.ndarray) -> np.ndarray:
        fore = self._fallback_forward(up)
        lateral = np.cross(up, fore)
        return np.column_stack((np.einsum('ij,ij->i', xyz, fore),
                                np.einsum('ij,ij->i', xyz, lateral),
                                np.einsum('ij,ij->i', xyz, up)))

    def _settle(self) -> None:
        """End of the window: fix the direction, or say why there is none."""
        self.settled = True
        total = self._sums.sum(axis=0)
        n = self._counts.sum()
        magnitude = float(np.linalg.norm(total)) / max(n, 1.0)
        advice = ("set the vertical axis explicitly (--axis z, or input.axis: z; '-z' upside "
                  'down) and, for a gravity-free input, --keep-gravity / '
                  'input.remove_gravity: false')
        if n == 0 or abs(magnitude - self.gravity) > contract.GRAVITY_TOLERANCE * self.gravity:
            self.failure = (f'no stable gravity found: the readings average {magnitude:.3g} '
                            f'm/s^2 over the first {self.window_ns * 1e-9:g} s, not g = '
                            f'{self.gravity:g}; {advice}')
            return
        if min(self._counts) > 0:
            first, second = (self._sums[i] / np.linalg.norm(self._sums[i]) for i in (0, 1))
            angle = math.degrees(math.acos(float(np.clip(first @ second, -1.0, 1.0))))
            if angle > contract.GRAVITY_STEADY_DEG:
                self.failure = (f'no stable gravity found: its direction turned {angle:.1f} '
                                f'deg within the first {self.window_ns * 1e-9:g} s (the seat '
                                f'was moving); {advice}')
                return
        self.up = total / np.linalg.norm(total)
        self._axes = self._levelled(self.up)

    @property
    def tilt_deg(self) -> float | None:
        """Angle between the vertical found (or set) and the sensor's +z, degrees."""
        if self.up is None:
            return None
        return math.degrees(math.acos(float(np.clip(self.up[2], -1.0, 1.0))))

    def describe(self) -> str:
        """One line for the summary and /diagnostics."""
        if self.failure is not None:
            return self.failure
        if self.up is None:
            pauses = f'{self.restarts} input pause' + ('s' if self.restarts > 1 else '')
            restarted = (f' (restarted after {pauses} longer than {self.max_gap_ns * 1e-9:g} '
                         's)' if self.restarts else '')
            return (f'vertical: auto, estimating gravity over the first '
                    f'{self.window_ns * 1e-9:g} s{restarted}')
        how = 'auto (gravity found from the readings)' if self.automatic else self.vertical
        if self.requested != self.vertical:
            how += ' (auto needs gravity in the readings; this input is gravity-free)'
        x, y, z = self.up
        return (f'vertical: {how}, up = ({x:+.4f}, {y:+.4f}, {z:+.4f}) in sensor axes, '
                f'{self.tilt_deg:.2f} deg from sensor z; fore-aft from sensor {self.forward}; '
                + ('gravity removed' if self.remove_gravity else 'gravity kept (input is '
                                                                  'gravity-free)'))
