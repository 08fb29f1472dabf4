"""Fill the node's output messages in place from model arrays.

Building a fresh message each tick costs more than the model step (a reused message with
numpy arrays assigned to fixed-size fields is far cheaper), so each publisher owns one
message that is refilled; the per-tick state goes out as CDR bytes refilled in place
(StateBytes).
"""

import numpy as np
from builtin_interfaces.msg import Time
from sensor_msgs.msg import Imu

from seat_occupant_sim import contract
from seat_occupant_sim.bag.fixed_cdr import HeaderedLayout, OCCUPANT_STATE_FIELDS
from seat_occupant_sim.ros.tick_planner import NS


def set_stamp(stamp: Time, stamp_ns: int) -> None:
    """Write integer nanoseconds into a builtin_interfaces/Time."""
    stamp.sec, stamp.nanosec = divmod(stamp_ns, NS)


class StateBytes:
    """The per-tick OccupantState as CDR bytes, refilled in one reused row of the layout the
    offline replay writes (bag/fixed_cdr.py): rclpy publishes bytes as they are, where a
    message object costs a conversion field by field, at each publish."""

    def __init__(self, frame_id: str) -> None:
        layout = HeaderedLayout(frame_id, OCCUPANT_STATE_FIELDS)
        self._raw = layout.blank(1)
        row = self._raw.view(layout.dtype)[0]
        self._row = row
        self._displacement, self._velocity = row['displacement'], row['velocity']

    def fill(self, stamp_ns: int, sim_time: float, seat: tuple[float, float, float],
             relative_displacement: np.ndarray, relative_velocity: np.ndarray,
             acceleration: np.ndarray) -> bytes:
        """The message for seat (displacement, velocity, acceleration) and body arrays."""
        row = self._row
        row['sec'], row['nanosec'] = divmod(stamp_ns, NS)
        row['sim_time'] = sim_time
        row['seat_displacement'], row['seat_velocity'], row['seat_acceleration'] = seat
        np.add(relative_displacement, seat[0], out=self._displacement)
        np.add(relative_velocity, seat[1], out=self._velocity)
        row['acceleration'] = acceleration
        row['relative_displacement'] = relative_displacement
        return self._raw.tobytes()


def fill_ratios(msg, stamp_ns: int, ratios) -> None:
    """AccelerationRatios from a RunningRatios."""
    set_stamp(msg.header.stamp, stamp_ns)
    msg.definition = ratios.definition
    msg.window_s = float(ratios.window_s)
    undefined = contract.UNDEFINED_OUT                 # ratios while the seat is still
    msg.peak = np.nan_to_num(ratios.peak(), nan=undefined, posinf=undefined, neginf=undefined)
    msg.rms = np.nan_to_num(ratios.rms(), nan=undefined, posinf=undefined, neginf=undefined)
    msg.seat_peak = float(ratios.seat_peak)
    msg.seat_rms = float(ratios.seat_rms)
    msg.sample_count = int(ratios.sample_count)


def fill_comfort(msg, stamp_ns: int, location: str, figures,
                 seat_percent: float = contract.UNDEFINED_OUT) -> None:
    """RideComfort from ComfortFigures of one location and its seat_percent
    (comfort.seat_value.published_seat_values)."""
    set_stamp(msg.header.stamp, stamp_ns)
    msg.location = location
    msg.weighting = figures.weighting
    for name in contract.COMFORT_FIELDS:
        setattr(msg, name, contract.published(getattr(figures, name)))
    msg.comfort = ' / '.join(figures.comfort)
    msg.seat_percent = seat_percent


def fill_health(msg, stamp_ns: int, fields: dict) -> None:
    """HealthExposure from comfort.health.message_fields (what the replay writes, too)."""
    set_stamp(msg.header.stamp, stamp_ns)
    for name, value in fields.items():
        setattr(msg, name, value)


def new_seat_imu(frame_id: str) -> Imu:
    """An Imu that carries only linear acceleration (REP 145: -1 marks the rest unknown)."""
    msg = Imu()
    msg.header.frame_id = frame_id
    msg.orientation_covariance[0] = -1.0
    msg.angular_velocity_covariance[0] = -1.0
    return msg


def fill_seat_imu(msg: Imu, stamp_ns: int, seat_acceleration: float) -> None:
    """The seat's vertical acceleration as an accelerometer reads it: +g at rest."""
    set_stamp(msg.header.stamp, stamp_ns)
    msg.linear_acceleration.z = float(seat_acceleration) + contract.GRAVITY_M_S2
