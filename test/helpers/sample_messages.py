"""Messages with a distinct value in every field, for round-trip tests."""

from seat_occupant_msgs.msg import OccupantState


def sample_state() -> OccupantState:
    """An OccupantState whose every field holds a different, recognisable value."""
    msg = OccupantState()
    msg.header.stamp.sec = 1_700_000_000
    msg.header.stamp.nanosec = 123_456_789
    msg.header.frame_id = 'seat'
    msg.sim_time = 12.5
    msg.seat_displacement = -0.0125
    msg.seat_velocity = 0.25
    msg.seat_acceleration = -9.80665
    msg.displacement = [0.01 * (i + 1) for i in range(6)]
    msg.velocity = [-0.1 * (i + 1) for i in range(6)]
    msg.acceleration = [1.5 * (i + 1) for i in range(6)]
    msg.relative_displacement = [1e-3 * (i + 7) for i in range(6)]
    return msg


def fields_of(msg) -> dict:
    """Field name -> plain Python value, recursing into nested messages."""
    out = {}
    for name in msg.get_fields_and_field_types():
        value = getattr(msg, name)
        if hasattr(value, 'get_fields_and_field_types'):
            out[name] = fields_of(value)
        elif hasattr(value, 'tolist'):
            out[name] = value.tolist()
        else:
            out[name] = list(value) if isinstance(value, (list, tuple)) else value
    return out
