"""CDR bytes of a visualization_msgs/MarkerArray built from visual.markers specs.

mcap_ros2's dynamic encoder takes ~3 ms for the occupant's 15 markers, which would make the
markers of a replayed hour (30 Hz) cost minutes; this writes the same bytes in ~0.1 ms. XCDR1
little endian as in fixed_cdr.py: each field aligned to its size from the end of the 4-byte
encapsulation header. The tests compare the bytes with mcap_ros2's encoder.
"""

from __future__ import annotations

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


def _string(text: str) -> bytes:
    data = text.encode()
    return _UINT.pack(len(data) + 1) + data + b'\0'


def encode_marker_array(specs: Sequence[MarkerSpec], stamp_ns: int, frame_id: str,
                        lifetime: float) -> bytes:
    """The serialized MarkerArray (every marker ADD, identity orientation, no per-point
    colours, textures or meshes)."""
    return _layout(specs, stamp_ns, frame_id, lifetime)[0]


def _layout(specs: Sequence[MarkerSpec], stamp_ns: int, frame_id: str,
            lifetime: float) -> tuple[bytes, list[tuple[int, int, int, int]]]:
    """The bytes, and per marker the offsets of its stamp, pose, first point and text."""
    stamp = _STAMP.pack(*divmod(int(stamp_ns), 1_000_000_000))
    life = divmod(round(lifetime * 1e9), 1_000_000_000)
    frame = _string(frame_id)
    out = bytearray(CDR_LE)
    out += _UINT.pack(len(specs))
    offsets = []

    def align(size: int) -> None:
        out.extend(bytes(-(len(out) - 4) % size))

    for spec in specs:
        align(4)
        at_stamp = len(out)
        out += stamp
        out += frame
        align(4)
        out += _string(spec.ns)
        align(4)
        out += _IDS.pack(spec.id, spec.type, 0)
        align(8)
        at_pose = len(out)
        out += _POSE.pack(*spec.position, 0.0, 0.0, 0.0, 1.0, *spec.scale, *spec.rgba, *life,
                          False)
        align(4)
        out += _UINT.pack(len(spec.points))
        if spec.points:
            align(8)
        at_points = len(out)
        for point in spec.points:
            out += _POINT.pack(*point)
        out += _EMPTY_TEXTURE
        at_text = len(out) + _UINT.size
        out += _string(spec.text)
        align(4)
        out += _EMPTY_MESH
        offsets.append((at_stamp, at_pose, at_points, at_text))
    return bytes(out), offsets


class MarkerArrayEncoder:
    """encode_marker_array for a stream of arrays of one frame and lifetime, ~10x faster.

    Only poses, colours, points and label digits change from one array of the occupant to
    the next, so the bytes of each layout (the markers' namespaces, ids, types, point counts
    and text lengths) are kept and those fields written into a copy.
    """

    def __init__(self, frame_id: str, lifetime: float) -> None:
        self.frame_id, self.lifetime = frame_id, lifetime
        self.life = divmod(round(lifetime * 1e9), 1_000_000_000)
        self._templates: dict[tuple, tuple[bytes, list[tuple[int, int, int, int]]]] = {}

    def encode(self, specs: Sequence[MarkerSpec], stamp_ns: int) -> bytes:
        """The bytes encode_marker_array gives for these specs at ``stamp_ns``."""
        texts = [spec.text.encode() for spec in specs]
        key = tuple((spec.ns, spec.id, spec.type, len(spec.points), len(text))
                    for spec, text in zip(specs, texts))
        if key not in self._templates:
            self._templates[key] = _layout(specs, stamp_ns, self.frame_id, self.lifetime)
        template, offsets = self._templates[key]
        out = bytearray(template)
        sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
        for spec, text, (at_stamp, at_pose, at_points, at_text) in zip(specs, texts, offsets):
            _STAMP.pack_into(out, at_stamp, sec, nanosec)
            _POSE.pack_into(out, at_pose, *spec.position, 0.0, 0.0, 0.0, 1.0, *spec.scale,
                            *spec.rgba, *self.life, False)
            for k, point in enumerate(spec.points):
                _POINT.pack_into(out, at_points + k * _POINT.size, *point)
            out[at_text:at_text + len(text)] = text
        return bytes(out)
