"""Vectorised CDR encoding of messages that are a Header followed by fixed-size numbers.

An offline replay writes one OccupantState per input sample: hundreds of thousands a minute of
log. mcap_ros2's dynamic encoder takes ~30 us a message; this fills a numpy table whose rows are
the messages' CDR bytes. The layout follows XCDR1 (what ROS 2 Jazzy publishes): a 4-byte
encapsulation header, then each field aligned to its own size counted from the end of that
header. The tests compare the bytes with mcap_ros2's encoder and with rclpy's serialiser.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

CDR_LE = b'\x00\x01\x00\x00'
# OccupantState after its header, in .msg order: (field, numpy type, count).
OCCUPANT_STATE_FIELDS = (
    ('sim_time', '<f8', 1), ('seat_displacement', '<f8', 1), ('seat_velocity', '<f8', 1),
    ('seat_acceleration', '<f8', 1), ('displacement', '<f8', 6), ('velocity', '<f8', 6),
    ('acceleration', '<f8', 6), ('relative_displacement', '<f8', 6))


class HeaderedLayout:
    """CDR rows of one message type whose frame_id is the same in every row."""

    def __init__(self, frame_id: str, fields: Sequence[tuple[str, str, int]]) -> None:
        name = frame_id.encode() + b'\x00'
        prefix = CDR_LE + b'\x00' * 8 + len(name).to_bytes(4, 'little') + name
        names, formats, offsets = ['sec', 'nanosec'], ['<i4', '<u4'], [4, 8]
        position = len(prefix) - len(CDR_LE)           # alignment counts from the body
        for field, dtype, count in fields:
            size = np.dtype(dtype).itemsize
            position = (position + size - 1) // size * size
            names.append(field)
            formats.append((dtype, (count,)) if count > 1 else dtype)
            offsets.append(position + len(CDR_LE))
            position += size * count
        self.size = position + len(CDR_LE)
        self.dtype = np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                               'itemsize': self.size})
        self._prefix = np.frombuffer(prefix, np.uint8)

    def encode(self, stamp_ns: np.ndarray, **columns: np.ndarray) -> np.ndarray:
        """(rows, size) uint8: one message a row; every field of the layout must be given."""
        stamp_ns = np.asarray(stamp_ns, dtype=np.int64)
        table = np.zeros(len(stamp_ns), self.dtype)
        raw = table.view(np.uint8).reshape(len(stamp_ns), self.size)
        raw[:, :len(self._prefix)] = self._prefix
        table['sec'], table['nanosec'] = np.divmod(stamp_ns, 1_000_000_000)
        missing = set(self.dtype.names[2:]) - set(columns)
        if missing:
            raise ValueError(f'missing fields: {", ".join(sorted(missing))}')
        for field, values in columns.items():
            table[field] = values
        return raw
