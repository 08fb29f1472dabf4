"""MCAP in the rosbag2 shape, without rclpy: message definitions, a writer, a damage-tolerant
seat-motion reader and the playback timing of live replay (pure I/O: the offline engine
that drives the model over a log is seat_occupant_sim.offline).

The names below load on first use (PEP 562), so a command that needs one submodule (the
CLI's seat message types, say) does not import the mcap reader and writer with it.
"""

from seat_occupant_sim.lazy_exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'DefinitionNotFound': 'definitions', 'DefinitionSource': 'definitions',
    'MessageDefinition': 'definitions', 'QosProfile': 'qos', 'QueuedWriter': 'queued_writer',
    'WriterStatus': 'queued_writer', 'SeatBlock': 'seat_log', 'SeatMotionError': 'seat_log',
    'SeatMotionLog': 'seat_log', 'read_seat_motion': 'seat_log', 'Ros2McapWriter': 'writer',
})
