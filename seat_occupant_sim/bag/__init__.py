"""MCAP in the rosbag2 shape, without rclpy: message definitions, a writer, a damage-tolerant
seat-motion reader, offline replay and the playback timing of live replay."""

from seat_occupant_sim.bag.definitions import (DefinitionNotFound, DefinitionSource,
                                               MessageDefinition)
from seat_occupant_sim.bag.qos import QosProfile
from seat_occupant_sim.bag.queued_writer import QueuedWriter, WriterStatus
from seat_occupant_sim.bag.seat_log import (SeatBlock, SeatMotionError, SeatMotionLog,
                                            read_seat_motion)
from seat_occupant_sim.bag.writer import Ros2McapWriter

__all__ = [
    'DefinitionNotFound', 'DefinitionSource', 'MessageDefinition', 'QosProfile', 'QueuedWriter',
    'Ros2McapWriter', 'SeatBlock', 'SeatMotionError', 'SeatMotionLog', 'WriterStatus',
    'read_seat_motion',
]
