"""CDR bytes of a visualization_msgs/MarkerArray built from visual.markers specs.

mcap_ros2's dynamic encoder takes ~3 ms for the occupant's 15 markers, which would make the
markers of a replayed hour (30 Hz) cost minutes; this writes the same bytes in ~0.1 ms. XCDR1
little endian as in fixed_cdr.py: each field aligned to its size from the end of the 4-byte
encapsulation header. The tests compare the bytes with mcap_ros2's encoder.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Sequence

from seat_occupant_sim.bag.fixed_cdr import CDR_LE
from seat_occupant_sim.visual.markers import MarkerSpec


_STAMP = struct.Struct('<iI')
_IDS = struct.Struct('<iii')
_POSE = struct.Struct('<10d4fiI?')          # pose, scale, color, lifetime, frame_locked
_POINT = struct.Struct('<ddd')
_UINT = struct.Struct('<I')


def _aligned(*parts: bytes) -> bytes:
    """Parts each padded to 4 bytes: for runs that start 4-aligned and hold nothing wider."""
    return b''.join(p + bytes(-len(p) % 4) for p in parts)


_EMPTY = _UINT.pack(1) + b'\0'
# colors[], texture_resource, texture (stamp, frame_id, format, data[]), uv_coordinates[]
_EMPTY_TEXTURE = _aligned(_UINT.pack(0), _EMPTY, _STAMP.pack(0, 0), _EMPTY, _EMPTY,
                          _UINT.pack(0), _UINT.pack(0))
# after the text: mesh_resource, mesh_file (filename, data[]), mesh_use_embedded_materials
_EMPTY_MESH = _aligned(_EMPTY, _EMPTY, _UINT.pack(0)) + b'\0'


@functools.lru_cache(maxsize=1024)
def _string(text: str) -> bytes:
    """A CDR string (namespaces and labels repeat from one array to the next: cached)."""
    data = text.encode()
    return _UINT.pack(len(data) + 1) + data + b'\0'


def encode_marker_array(specs: Sequence[MarkerSpec], stamp_ns: int, frame_id: str,
                        lifetime: float) -> bytes:
    """The serialized MarkerArray (every marker ADD, identity orientation, no per-point
    colours, textures or meshes).

    The parts are joined once at the end and the position (for alignment) is kept in a
    local count: appending to a bytearray field by field made the markers of a replay's
    OUT file cost more than everything else in it.
    """
    header = _STAMP.pack(*divmod(int(stamp_ns), 1_000_000_000)) + _string(frame_id)
    life = divmod(round(lifetime * 1e9), 1_000_000_000)
    parts = [CDR_LE, _UINT.pack(len(specs))]
    n = 4                                   # bytes after the encapsulation header
    for spec in specs:
        ns = _string(spec.ns)
        parts.append(_PAD[-n % 4])
        n += -n % 4
        parts += (header, _PAD[-len(header) % 4], ns, _PAD[-len(ns) % 4])
        n += len(header) + (-len(header) % 4) + len(ns) + (-len(ns) % 4)
        ids = _IDS.pack(spec.id, spec.type, 0)
        parts.append(ids)
        n += len(ids)
        parts.append(_PAD[-n % 8])
        n += -n % 8
        parts.append(_POSE.pack(*spec.position, 0.0, 0.0, 0.0, 1.0, *spec.scale, *spec.rgba,
                                *life, False))
        n += _POSE.size
        parts.append(_PAD[-n % 4])
        n += -n % 4
        parts.append(_UINT.pack(len(spec.points)))
        n += 4
        if spec.points:
            parts.append(_PAD[-n % 8])
            n += -n % 8
            parts.append(_POINTS[len(spec.points)].pack(*(c for p in spec.points for c in p)))
            n += _POINT.size * len(spec.points)
        text = _string(spec.text)
        parts += (_EMPTY_TEXTURE, text)
        n += len(_EMPTY_TEXTURE) + len(text)
        parts += (_PAD[-n % 4], _EMPTY_MESH)
        n += -n % 4 + len(_EMPTY_MESH)
    return b''.join(parts)


_PAD = tuple(bytes(k) for k in range(8))


class _PointStructs(dict):
    """struct.Struct of k points (3 doubles each), made on first use."""

    def __missing__(self, count: int) -> struct.Struct:
        self[count] = struct.Struct(f'<{3 * count}d')
        return self[count]


_POINTS = _PointStructs()
