"""Vectorised CDR encoding of messages that are a Header followed by fixed-size numbers (and
strings that are the same in every message).

An offline replay writes one OccupantState per input sample: hundreds of thousands a minute of
log. mcap_ros2's dynamic encoder works message by message in Python; this fills a numpy table
whose rows are the messages' CDR bytes. The layout follows XCDR1 (what ROS 2 Jazzy
publishes): a 4-byte encapsulation header, then each field aligned to its own size counted from the end of that
header; a string is a uint32 length (with the NUL) and its bytes. The tests compare the bytes
with mcap_ros2's encoder and with rclpy's serialiser.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

from seat_occupant_sim import contract

CDR_LE = b'\x00\x01\x00\x00'
# After the header, in .msg order: (field, numpy type, count) or (field, 'string', the text).
OCCUPANT_STATE_FIELDS = tuple((name, '<f8', 6 if name in contract.BODY_ARRAY_FIELDS else 1)
                              for name in contract.STATE_FIELDS)


def ride_comfort_fields(location: str, weighting: str, comfort: str) -> tuple:
    """RideComfort's fields: its strings are constant for one location and comfort class, so
    a layout per (location, weighting, class) encodes it like the fixed-size messages."""
    numbers = [(name, '<f8', 1) for name in contract.COMFORT_FIELDS]
    return (('location', 'string', location), ('weighting', 'string', weighting),
            *numbers[:-1], ('comfort', 'string', comfort), numbers[-1],
            (contract.SEAT_FIELD, '<f8', 1))


HEALTH_STRINGS = ('factors', 'axes', 'dominant_axis', 'zone')


def health_exposure_fields(factors: str, axes: str, dominant_axis: str, zone: str) -> tuple:
    """HealthExposure's fields: a layout per set of its strings, as for RideComfort."""
    flags = tuple((name, 'u1', 1) for name in ('exceeds_action', 'exceeds_limit',
                                               'vdv_exceeds_action', 'vdv_exceeds_limit'))
    return (('factors', 'string', factors), ('axes', 'string', axes), ('exposure_s', '<f8', 1),
            ('a_w', '<f8', 3), ('k', '<f8', 3), ('dominant_axis', 'string', dominant_axis),
            ('a8', '<f8', 1), ('vdv', '<f8', 1), *flags, ('zone', 'string', zone))


ACCELERATION_RATIOS_FIELDS = (
    ('definition', 'string', contract.RATIOS_DEFINITION), ('window_s', '<f8', 1),
    ('peak', '<f8', 6), ('rms', '<f8', 6), ('seat_peak', '<f8', 1), ('seat_rms', '<f8', 1),
    ('sample_count', '<u4', 1))


class HeaderedLayout:
    """CDR rows of one message type whose frame_id (and any string field) is constant."""

    def __init__(self, frame_id: str, fields: Sequence[tuple[str, str, object]]) -> None:
        template = bytearray(CDR_LE + bytes(8))             # stamp: filled per row
        names, formats, offsets = ['sec', 'nanosec'], ['<i4', '<u4'], [4, 8]

        def align(size: int) -> None:
            template.extend(bytes(-(len(template) - len(CDR_LE)) % size))

        def string(text: str) -> None:
            data = text.encode() + b'\x00'
            align(4)
            template.extend(len(data).to_bytes(4, 'little') + data)

        string(frame_id)
        for field, dtype, count in fields:
            if dtype == 'string':
                string(str(count))
                continue
            size = np.dtype(dtype).itemsize
            align(size)
            names.append(field)
            formats.append((dtype, (count,)) if count > 1 else dtype)
            offsets.append(len(template))
            template.extend(bytes(size * count))
        self.size = len(template)
        self.dtype = np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                               'itemsize': self.size})
        self._template = np.frombuffer(bytes(template), np.uint8)
        self._packer, self._plan = _packing(bytes(template), names, formats, offsets)
        self._numbers = set(names[2:])

    def blank(self, rows: int) -> np.ndarray:
        """(rows, size) uint8 messages with every number 0 (strings and padding set); a
        view as ``self.dtype`` gives their fields."""
        raw = np.empty((rows, self.size), np.uint8)
        raw[:] = self._template
        return raw

    def encode(self, stamp_ns: np.ndarray, **columns: np.ndarray) -> np.ndarray:
        """(rows, size) uint8: one message a row; every numeric field must be given."""
        stamp_ns = np.asarray(stamp_ns, dtype=np.int64).reshape(-1)
        missing = set(self.dtype.names[2:]) - set(columns)
        if missing:
            raise ValueError(f'missing fields: {", ".join(sorted(missing))}')
        raw = self.blank(len(stamp_ns))
        table = raw.view(self.dtype).reshape(-1)
        table['sec'], table['nanosec'] = np.divmod(stamp_ns, 1_000_000_000)
        for field, values in columns.items():
            table[field] = values
        return raw

    def message(self, stamp_ns: int, **values) -> bytes:
        """One message's bytes, as ``encode`` gives its row, packed by one struct: for
        messages that come one at a time, where a table's numpy calls cost more than the
        message."""
        if values.keys() != self._numbers:
            raise ValueError(f'fields {sorted(values)}, expected {sorted(self._numbers)}')
        values['sec'], values['nanosec'] = divmod(int(stamp_ns), 1_000_000_000)
        args = []
        for item, kind, count in self._plan:
            if kind is None:
                args.append(item)
            elif count == 1:
                args.append(kind(values[item]))
            else:
                args.extend(map(kind, np.asarray(values[item]).reshape(count).tolist()))
        return self._packer.pack(*args)


_STRUCT_CODES = {'f8': ('d', float), 'i4': ('i', int), 'u4': ('I', int), 'u1': ('B', int)}


def _packing(template: bytes, names: list, formats: list, offsets: list) -> tuple:
    """A little-endian struct of the whole message and its plan: (constant bytes, None, 0)
    for the template's strings and padding, (field, conversion, count) for each number."""
    codes, plan, at = ['<'], [], 0
    for name, kind, offset in zip(names, formats, offsets):
        dtype, (count,) = kind if isinstance(kind, tuple) else (kind, (1,))
        code, convert = _STRUCT_CODES[np.dtype(dtype).str.lstrip('<|')]
        if offset > at:
            codes.append(f'{offset - at}s')
            plan.append((template[at:offset], None, 0))
        codes.append(f'{count}{code}')
        plan.append((name, convert, count))
        at = offset + np.dtype(dtype).itemsize * count
    if at < len(template):
        codes.append(f'{len(template) - at}s')
        plan.append((template[at:], None, 0))
    return struct.Struct(''.join(codes)), plan
