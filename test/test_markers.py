"""The marker geometry, its CDR bytes and the markers in a replay's OUT file."""

import math

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from seat_occupant_sim.bag.marker_cdr import encode_marker_array, MarkerArrayEncoder
from seat_occupant_sim.offline.replay import ReplayOptions, run_replay
from seat_occupant_sim.bag.writer import Ros2McapWriter
from seat_occupant_sim.model import BODY_NAMES, IntegrationParams, load_preset
from seat_occupant_sim.model.topology import ELEMENT_NAMES, element_joins
from seat_occupant_sim.visual.marker_geometry import (
    LINE_LIST, NOMINAL_XZ, OccupantMarkers, ar_colour)
from test_bag_fixtures import imu_log

PARAMS = load_preset('muksian_nash_1974')


def marker_array_dict(specs, stamp_ns: int, frame_id: str, lifetime: float) -> dict:
    """The MarkerArray as nested dicts, for mcap_ros2's encoder (the reference)."""
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    life_sec, life_nanosec = divmod(round(lifetime * 1e9), 1_000_000_000)
    header = {'stamp': {'sec': sec, 'nanosec': nanosec}, 'frame_id': frame_id}
    return {'markers': [{
        'header': header, 'ns': s.ns, 'id': s.id, 'type': s.type, 'action': 0,
        'pose': {'position': dict(zip('xyz', s.position)),
                 'orientation': {'x': 0.0, 'y': 0.0, 'z': 0.0, 'w': 1.0}},
        'scale': dict(zip('xyz', s.scale)), 'color': dict(zip('rgba', s.rgba)),
        'lifetime': {'sec': life_sec, 'nanosec': life_nanosec}, 'frame_locked': False,
        'points': [dict(zip('xyz', p)) for p in s.points], 'text': s.text,
    } for s in specs]}


def test_colour_map_runs_blue_green_yellow_red_and_grey_when_undefined():
    assert ar_colour(0.0) == (0.0, 0.2, 1.0, 1.0)
    assert ar_colour(1.0) == (0.0, 0.8, 0.2, 1.0)
    assert ar_colour(3.0) == ar_colour(7.0) == (1.0, 0.0, 0.0, 1.0)
    assert ar_colour(float('nan')) == (0.5, 0.5, 0.5, 1.0)
    assert ar_colour(1.5)[0] == pytest.approx(0.5)


def test_joins_are_the_topology_elements_and_bodies_move_by_scale_times_displacement():
    markers = OccupantMarkers(PARAMS, scale=10.0)
    displacement = np.array([0.001, -0.002, 0.0, 0.003, 0.0, -0.001])
    specs = markers.build(displacement, 0.05, [1.2] * 6)
    bodies = {s.id: s for s in specs if s.ns == 'bodies'}
    for i, name in enumerate(BODY_NAMES):
        assert bodies[i].position[2] == pytest.approx(NOMINAL_XZ[name][1] + 10 * displacement[i])
    seat = next(s for s in specs if s.ns == 'seat')
    assert seat.position[2] < 0.0                       # relative: the seat stays put
    joins = next(s for s in specs if s.ns == 'joins')
    assert joins.type == LINE_LIST
    expected = {element_joins(n, PARAMS.thorax_anchor) for n in ELEMENT_NAMES}
    assert len(joins.points) == 2 * len(expected)
    absolute = OccupantMarkers(PARAMS, scale=10.0, motion='absolute').build(
        displacement, 0.05, [1.2] * 6)
    lifted = {s.id: s for s in absolute if s.ns == 'bodies'}
    assert lifted[0].position[2] == pytest.approx(bodies[0].position[2] + 0.5)
    labels = [s.text for s in specs if s.ns == 'labels']
    assert labels[0] == 'head 1.20'


def test_marker_bytes_are_what_mcap_ros2_encodes(tmp_path):
    specs = OccupantMarkers(PARAMS).build([0.001, 0.0, -0.002, 0.0, 0.0, 0.001], 0.01,
                                          [1.0, 0.5, 2.0, 13.5, math.nan, 1.2])
    with Ros2McapWriter(tmp_path / 'x.mcap') as writer:
        for stamp, frame, life in ((1_000_000_005, 'seat', 0.1), (7, 'a_longer_frame', 2.5)):
            reference = writer.encode('visualization_msgs/msg/MarkerArray',
                                      marker_array_dict(specs, stamp, frame, life))
            assert encode_marker_array(specs, stamp, frame, life) == reference


def test_the_block_encoder_gives_the_same_bytes_as_each_array_alone():
    """MarkerArrayEncoder writes many states into copies of a layout: stamps, poses, colours,
    points and labels must all be rewritten (two states of one layout), a new label length
    makes a new layout, and the geometry of many states is the geometry of each."""
    geometry = OccupantMarkers(PARAMS, motion='absolute')
    encoder = MarkerArrayEncoder('seat', 0.1)
    rng = np.random.default_rng(5)
    peaks = np.array([[1.0, 0.5, 2.0, 3.5, 1.1, 1.2], [0.7, 0.9, 2.5, 1.5, 1.0, 2.2],
                      [10.25, math.nan, 0.5, 0.25, 1.0, 2.0]])
    displacement, seat = rng.normal(scale=1e-3, size=(3, 6)), np.array([0.0, 0.01, -0.02])
    stamps = 1_700_000_000_000_000_000 + 33_333_333 * np.arange(3)
    frames = geometry.frames(displacement, seat, peaks)
    payloads = encoder.encode(frames, stamps)
    for k in range(3):
        specs = geometry.build(displacement[k], seat[k], peaks[k])
        assert frames.specs(k) == specs
        assert payloads[k] == encode_marker_array(specs, int(stamps[k]), 'seat', 0.1)
    assert len(encoder._templates) == 2


def test_replay_out_has_markers_that_rosbags_reads(tmp_path):
    log = imu_log(tmp_path / 'drive', count=4000)        # the first 2 s find the vertical
    out = tmp_path / 'out.mcap'
    run_replay(log, PARAMS, IntegrationParams(),
               options=ReplayOptions(out=out, markers_rate_hz=20.0))
    with AnyReader([out]) as reader:
        connections = [c for c in reader.connections if c.topic == '/occupant/markers']
        arrays = [(t, reader.deserialize(raw, c.msgtype))
                  for c, t, raw in reader.messages(connections=connections)]
        states = {t: reader.deserialize(raw, c.msgtype) for c, t, raw in reader.messages(
            connections=[c for c in reader.connections if c.topic == '/occupant/state'])}
    assert connections[0].msgtype == 'visualization_msgs/msg/MarkerArray'
    assert len(arrays) == 39             # 2 s at 20 Hz, the first one period on (the node's)
    heads = []
    for log_time, array in arrays:
        head = next(m for m in array.markers if m.ns == 'bodies' and m.id == 0)
        state = states[log_time]                             # written right after its state
        stamp = head.header.stamp.sec * 10**9 + head.header.stamp.nanosec
        assert stamp == state.header.stamp.sec * 10**9 + state.header.stamp.nanosec
        assert head.pose.position.z == pytest.approx(
            NOMINAL_XZ['head'][1] + 20.0 * state.relative_displacement[0])
        heads.append(head.pose.position.z)
    assert np.ptp(heads) > 1e-3
    labels = [m.text for m in arrays[-1][1].markers if m.ns == 'labels']
    assert labels[0].startswith('head ') and labels[0] != 'head -'


def test_replay_command_leaves_markers_out_at_rate_zero(tmp_path, capsys):
    from seat_occupant_sim.cli import main as cli
    log = imu_log(tmp_path / 'drive', count=500)
    out = tmp_path / 'out.mcap'
    assert cli(['replay', str(log), '--out', str(out), '--markers-rate', '0',
                '--no-progress']) == 0
    with AnyReader([out]) as reader:
        assert '/occupant/markers' not in {c.topic for c in reader.connections}
    assert cli(['replay', str(log), '--out', str(out), '--markers-rate', '-1',
                '--overwrite']) == 1
    assert 'markers_rate_hz must be >= 0' in capsys.readouterr().err


@pytest.mark.parametrize('seat', ['car_cushion', 'suspension_seat'])
def test_a_seat_under_the_pelvis_is_drawn_and_moves_by_its_travel(seat):
    """The floor below the seat surface, the cushion's springs between them (and a suspension
    seat's frame and linkage): the floor moves against the seat surface by the pelvis's travel
    over it, the frame by its own less the pelvis's, scaled as the bodies are."""
    from seat_occupant_sim.model import model_from_options
    params, _ = model_from_options({'input.mounting': 'floor', 'seat.preset': seat})
    markers = OccupantMarkers(params, scale=10.0)
    at_rest = {s.ns: s for s in markers.build(np.zeros(6), 0.0, [1.0] * 6)}
    travel = (0.004, 0.010)                           # pelvis, frame over the floor (m)
    moved = {s.ns: s for s in markers.build(np.zeros(6), 0.0, [1.0] * 6, travel)}
    suspended = seat == 'suspension_seat'
    assert {'floor', 'cushion'} <= set(moved) and ('seat_frame' in moved) == suspended \
        and ('suspension' in moved) == suspended
    assert moved['seat'].position == at_rest['seat'].position       # the seat surface stays
    assert moved['floor'].position[2] == pytest.approx(at_rest['floor'].position[2] - 0.04)
    springs = np.array(moved['cushion'].points)
    assert len(springs) == 4 and np.all(springs[1::2, 2] < springs[0::2, 2])   # top to bottom
    if suspended:
        assert moved['seat_frame'].position[2] == pytest.approx(
            at_rest['seat_frame'].position[2] + 10.0 * (travel[1] - travel[0]))
        bars = np.array(moved['suspension'].points)
        assert bars[:, 2].min() == pytest.approx(moved['floor'].position[2] + 0.01)  # on it
    else:
        assert springs[1, 2] == pytest.approx(moved['floor'].position[2] + 0.01)
    plain = OccupantMarkers(PARAMS).build(np.zeros(6), 0.0, [1.0] * 6)
    assert {s.ns for s in plain}.isdisjoint({'floor', 'cushion', 'seat_frame', 'suspension'})


def test_replay_out_draws_the_seats_travel(tmp_path):
    """A floor log (rosbags' writer, a 1.5 Hz sine from numpy) replayed on the suspension
    seat: the drawn floor moves against the seat surface by 20 x the pelvis's travel over it,
    whose settled amplitude is the linearised seat's |T - 1| x the floor's displacement
    (linear.floor_response, column 6: the seat surface over the floor), the occupant's own
    forces off."""
    from seat_occupant_sim.model import model_from_options
    from seat_occupant_sim.model.linear import floor_response
    from test_bag_fixtures import GRAVITY, T0_NS, write_foreign, imu
    params = model_from_options({'input.mounting': 'floor', 'seat.preset': 'suspension_seat',
                                 'model.heartbeat.enabled': False,
                                 'model.diaphragm.enabled': False})
    f_hz, amplitude = 1.5, 0.5              # within the suspension's free travel: linear
    t = np.arange(20000) / 1000.0
    log = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (T0_NS + k * 10**6, imu(T0_NS + k * 10**6, float(z) + GRAVITY))
        for k, z in enumerate(amplitude * np.sin(2 * np.pi * f_hz * t))]})
    out = tmp_path / 'out.mcap'
    run_replay(log, *params, axis='z', options=ReplayOptions(out=out, markers_rate_hz=50.0))
    with AnyReader([out]) as reader:
        connections = [c for c in reader.connections if c.topic == '/occupant/markers']
        arrays = [(t, reader.deserialize(raw, c.msgtype))
                  for c, t, raw in reader.messages(connections=connections)]
    rest = {s.ns: s.position[2] for s in OccupantMarkers(params[0]).build(
        np.zeros(6), 0.0, [1.0] * 6)}
    settled = [rest['floor'] - next(m for m in a.markers if m.ns == 'floor').pose.position.z
               for log_time, a in arrays if log_time >= T0_NS + 12 * 10**9]
    drawn = np.ptp(settled) / 2 / 20.0                       # the default scale
    linear = abs(floor_response(params[0], [f_hz])[0, 6] - 1) * amplitude / (2 * np.pi * f_hz) ** 2
    # measured 0.025 % apart (the heart and diaphragm forces, off here, add 8.5 %); the
    # markers sample the travel at 50 Hz (up to 0.2 % of a 1.5 Hz peak): held at 1 %
    assert drawn == pytest.approx(linear, rel=0.01)
