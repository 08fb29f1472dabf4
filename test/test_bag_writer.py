"""The writer's files are rosbag2-shaped and decode in independent readers, message by message."""

import struct
import sys
import textwrap

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2._dynamic import serialize_dynamic
from rosbags.highlevel import AnyReader

from seat_occupant_sim.bag.definitions import DefinitionSource
from seat_occupant_sim import contract
from seat_occupant_sim.bag.fixed_cdr import (ACCELERATION_RATIOS_FIELDS, OCCUPANT_STATE_FIELDS,
                                             HeaderedLayout, ride_comfort_fields)
from seat_occupant_sim.bag.qos import QosProfile, parse_profiles
from seat_occupant_sim.bag.writer import Ros2McapWriter
from helpers.processes import run_with_file_size_limit
from test_bag_fixtures import REPO, T0_NS, TYPESTORE, imu, occupant_msgs, serialize

STATE = 'seat_occupant_msgs/msg/OccupantState'


def _state(i: int):
    t = TYPESTORE.types
    return t[STATE](t['std_msgs/msg/Header'](t['builtin_interfaces/msg/Time'](1, i), 'seat'),
                    i * 0.5, 1.0, 2.0, 3.0, np.arange(6.0) + i, np.arange(6.0) - i,
                    np.full(6, i * 0.25), np.arange(6.0) * i)


def _write_sample(path, compression='zstd', chunk_size=4096, background=False):
    """Singles, rows (list and array columns) and inserted low-rate messages."""
    with Ros2McapWriter(path, compression=compression, chunk_size=chunk_size,
                        background=background) as writer:
        imu_id = writer.add_topic('seat/imu', 'sensor_msgs/msg/Imu',
                                  qos_profiles=[QosProfile(reliability='best_effort')])
        state_id = writer.add_topic('/occupant/state', STATE)
        diag_id = writer.add_topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray')
        expected = []
        for i in range(50):                                          # single messages
            message = imu(T0_NS + i, float(i), frame_id='f' * (i % 9))
            writer.write(imu_id, serialize(message), T0_NS + i * 1000)
            expected.append(('/seat/imu', T0_NS + i * 1000, message))
        times = T0_NS + 10**6 + np.arange(300, dtype=np.int64) * 1000
        imus = [imu(int(t), float(k)) for k, t in enumerate(times)]
        states = [_state(k) for k in range(300)]
        state_rows = np.array([np.frombuffer(serialize(s), np.uint8) for s in states])
        diag = TYPESTORE.types['diagnostic_msgs/msg/DiagnosticArray'](
            TYPESTORE.types['std_msgs/msg/Header'](
                TYPESTORE.types['builtin_interfaces/msg/Time'](0, 0), ''), [])
        writer.write_rows([imu_id, state_id], [[serialize(m) for m in imus], state_rows],
                          times, after=[(99, diag_id, serialize(diag)),
                                        (299, diag_id, serialize(diag))])
        for k, t in enumerate(times):
            expected += [('/seat/imu', int(t), imus[k]), ('/occupant/state', int(t), states[k])]
            if k in (99, 299):
                expected.append(('/diagnostics', int(t), diag))
    return expected


def _same(a, b) -> bool:
    if hasattr(a, '__msgtype__'):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__
                   if f != '__msgtype__')
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    return a == b


@pytest.mark.parametrize('compression', ['none', 'lz4', 'zstd'])
def test_rosbags_reads_every_message_back_in_file_order(tmp_path, compression):
    path = tmp_path / 'a.mcap'
    expected = _write_sample(path, compression)
    with AnyReader([path]) as reader:
        got = [(c.topic, t, reader.deserialize(raw, c.msgtype)) for c, t, raw in
               reader.messages()]
        counts = {c.topic: c.msgcount for c in reader.connections}
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    assert len(got) == len(expected)
    assert all(g[0] == e[0] and g[1] == e[1] and _same(g[2], e[2])
               for g, e in zip(got, expected))
    assert counts == {'/seat/imu': 350, '/occupant/state': 300, '/diagnostics': 2}
    assert qos['/seat/imu'][0].reliability.name == 'BEST_EFFORT'


def test_mcap_reader_with_the_ros2_decoder_decodes_every_message(tmp_path):
    path = tmp_path / 'a.mcap'
    expected = _write_sample(path)
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded = list(reader.iter_decoded_messages(log_time_order=False))
    assert len(decoded) == len(expected)
    for (schema, channel, message, ros), (topic, log_time, want) in zip(decoded, expected):
        assert (channel.topic, message.log_time, message.publish_time) == (topic, log_time,
                                                                            log_time)
        if topic == '/occupant/state':
            assert list(ros.acceleration) == list(want.acceleration)
        elif topic == '/seat/imu':
            assert ros.linear_acceleration.z == want.linear_acceleration.z
            assert ros.header.frame_id == want.header.frame_id


def test_file_has_the_rosbag2_storage_mcap_shape(tmp_path):
    path = tmp_path / 'a.mcap'
    _write_sample(path)
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == 'ros2'
    assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
    assert {s.name for s in summary.schemas.values()} == {
        'sensor_msgs/msg/Imu', STATE, 'diagnostic_msgs/msg/DiagnosticArray'}
    for channel in summary.channels.values():
        assert channel.message_encoding == 'cdr'
        assert parse_profiles(channel.metadata['offered_qos_profiles'])
        assert channel.metadata['topic_type_hash'].startswith('RIHS01_') or \
            channel.topic == '/occupant/state'
    bag = yaml.safe_load(metadata['rosbag2']['serialized_metadata'])
    assert bag['version'] == 9 and bag['storage_identifier'] == 'mcap'
    assert bag['message_count'] == summary.statistics.message_count == 652
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in bag['topics_with_message_count']}
    assert counts == {'/seat/imu': 350, '/occupant/state': 300, '/diagnostics': 2}
    assert bag['relative_file_paths'] == ['a.mcap']
    assert metadata['rosbag2']['ROS_DISTRO']
    assert summary.statistics.chunk_count > 5                     # 4 KiB chunks
    assert all(i.message_index_offsets for i in summary.chunk_indexes)


def test_existing_files_are_not_overwritten(tmp_path):
    path = tmp_path / 'a.mcap'
    path.write_bytes(b'precious')
    with pytest.raises(FileExistsError):
        Ros2McapWriter(path)
    assert path.read_bytes() == b'precious'
    Ros2McapWriter(path, overwrite=True).close()
    assert path.read_bytes() != b'precious'


def test_rows_are_split_at_chunk_boundaries_without_losing_order(tmp_path):
    path = tmp_path / 'a.mcap'
    with Ros2McapWriter(path, chunk_size=1024, compression='none') as writer:
        channel = writer.add_topic('/x', 'sensor_msgs/msg/Imu')
        times = np.arange(1000, dtype=np.int64) * 10
        writer.write_rows([channel], [[serialize(imu(int(t), 1.0, frame_id='f' * (t % 7)))
                                       for t in times]], times)   # unequal sizes
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        logged = [m.log_time for _, _, m in reader.iter_messages(log_time_order=False)]
        chunks = reader.get_summary().statistics.chunk_count
    assert logged == times.tolist()
    assert chunks > 100


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_the_chunk_thread_writes_the_bytes_of_the_synchronous_writer(tmp_path, compression):
    """background=True moves only where chunks are compressed and written, not what."""
    for mode in ('sync', 'thread'):                  # the file name is in the metadata
        (tmp_path / mode).mkdir()
        _write_sample(tmp_path / mode / 'a.mcap', compression, background=mode == 'thread')
    assert (tmp_path / 'thread/a.mcap').read_bytes() == (tmp_path / 'sync/a.mcap').read_bytes()


def test_rows_with_inserts_are_the_bytes_of_their_messages_written_one_by_one(tmp_path):
    """The one-message path is the reference for the block framing: the same messages (rows
    of one topic, inserts of two others after chosen rows, in several blocks) give the same
    file, chunk cuts and indexes included."""
    rng = np.random.default_rng(3)
    blocks = []
    for first in range(0, 2000, 500):
        times = T0_NS + (first + np.arange(500, dtype=np.int64)) * 1000
        rows = [serialize(imu(int(t), float(k), frame_id='f' * (k % 3)))
                for k, t in enumerate(times)]
        after = sorted((int(r), 2 + int(r) % 2, bytes(rng.integers(0, 255, 8 + int(r) % 50,
                                                                   np.uint8)))
                       for r in [0, 499, 499, *rng.integers(0, 500, 40)])
        blocks.append((times, rows, after))

    def write(path, by_rows):
        with Ros2McapWriter(path, chunk_size=1024, compression='none') as writer:
            imu_id = writer.add_topic('/x', 'sensor_msgs/msg/Imu')
            for topic in ('/a', '/b'):
                writer.add_topic(topic, 'sensor_msgs/msg/Imu')
            for times, rows, after in blocks:
                if by_rows:
                    writer.write_rows([imu_id], [rows], times, after=after)
                    continue
                inserts = list(after)
                for k, (t, payload) in enumerate(zip(times.tolist(), rows)):
                    writer.write(imu_id, payload, t)
                    while inserts and inserts[0][0] == k:
                        writer.write(inserts[0][1], inserts.pop(0)[2], t)
    for mode in ('rows', 'one_by_one'):
        (tmp_path / mode).mkdir()
        write(tmp_path / mode / 'a.mcap', mode == 'rows')
    assert (tmp_path / 'rows/a.mcap').read_bytes() == (tmp_path / 'one_by_one/a.mcap').read_bytes()
    with open(tmp_path / 'rows/a.mcap', 'rb') as stream:
        assert make_reader(stream).get_summary().statistics.chunk_count > 100


def test_a_disk_error_on_the_chunk_thread_raises_and_leaves_the_chunks_before_it(tmp_path):
    """A file-size limit stands in for a full disk (EFBIG): the producer hears of it at a
    later write and at close, and the file holds a gapless prefix of what was handed over."""
    script = textwrap.dedent(f'''
        import sys
        import numpy as np
        sys.path.insert(0, {str(REPO)!r}); sys.path.insert(0, {str(REPO / 'test')!r})
        from seat_occupant_sim.bag.writer import Ros2McapWriter
        from test_bag_fixtures import T0_NS, imu, serialize
        payload = serialize(imu(T0_NS, 9.8))
        writer = Ros2McapWriter(sys.argv[1], chunk_size=4096, compression='none',
                                background=True)
        key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
        handed = 0
        try:
            for block in range(200):
                times = T0_NS + (handed + np.arange(100, dtype=np.int64)) * 10**6
                writer.write_rows([key], [[payload] * 100], times)
                handed += 100
        except OSError as error:
            print('write', handed, error)
        try:
            writer.close()
        except OSError as error:
            print('close', error)
    ''')
    limit = 200_000
    path = tmp_path / 'a.mcap'
    done = run_with_file_size_limit(script, path, limit)
    assert done.returncode == 0, done.stderr
    write, close = done.stdout.splitlines()
    assert write.startswith('write ') and 'File too large' in write
    assert close.startswith('close ') and 'File too large' in close
    offered = int(write.split()[1]) + 100              # with the rows of the call that raised
    with open(path, 'rb') as stream:
        logged = [m.log_time for _, _, m in make_reader(stream).iter_messages(
            log_time_order=False)]
    assert 0 < len(logged) < offered and path.stat().st_size <= limit
    assert logged == (T0_NS + np.arange(len(logged), dtype=np.int64) * 10**6).tolist()
    with AnyReader([path]) as reader:                      # rosbags: by its end magic
        assert sum(1 for _ in reader.messages()) == len(logged)


def test_ratio_layout_with_its_constant_string_encodes_like_mcap_ros2():
    layout = HeaderedLayout('seat', ACCELERATION_RATIOS_FIELDS)
    row = layout.encode([5 * 10**9 + 3], window_s=[2.0], peak=np.arange(6.0)[None],
                        rms=np.ones((1, 6)), seat_peak=[1.5], seat_rms=[0.5],
                        sample_count=[123])
    ratios = 'seat_occupant_msgs/msg/AccelerationRatios'
    encode = serialize_dynamic(ratios, DefinitionSource().get(ratios).text)[ratios]
    assert row[0].tobytes() == bytes(encode({
        'header': {'stamp': {'sec': 5, 'nanosec': 3}, 'frame_id': 'seat'},
        'definition': 'sliding_window_abs_accel', 'window_s': 2.0,
        'peak': [0.0, 1.0, 2.0, 3.0, 4.0, 5.0], 'rms': [1.0] * 6, 'seat_peak': 1.5,
        'seat_rms': 0.5, 'sample_count': 123}))


@pytest.mark.parametrize('location, weighting, comfort', [
    ('seat', 'Wk', 'not uncomfortable'), ('seat_total', 'Wd+Wd+Wk', 'fairly uncomfortable'),
    ('h', 'W', '')])
def test_ride_comfort_layout_encodes_like_mcap_ros2(location, weighting, comfort):
    """A RideComfort per (location, class) layout: strings of every length and alignment."""
    values = dict(zip(contract.COMFORT_FIELDS + (contract.SEAT_FIELD,),
                      (0.5, 0.25, 1.5, 2.0, 3.0, 1.25, 1.75, 60.0, 87.5)))
    layout = HeaderedLayout('seat', ride_comfort_fields(location, weighting, comfort))
    row = layout.encode([7 * 10**9 + 11], **{k: [v] for k, v in values.items()})
    name = 'seat_occupant_msgs/msg/RideComfort'
    encode = serialize_dynamic(name, DefinitionSource().get(name).text)[name]
    theirs = bytes(encode({
        'header': {'stamp': {'sec': 7, 'nanosec': 11}, 'frame_id': 'seat'},
        'location': location, 'weighting': weighting, 'comfort': comfort, **values}))
    assert row[0].tobytes() == theirs
    assert layout.message(7 * 10**9 + 11, **values) == theirs      # one at a time, struct


def test_fixed_layout_encodes_the_bytes_of_mcap_ros2_and_rosbags():
    layout = HeaderedLayout('seat_frame', OCCUPANT_STATE_FIELDS)
    rng = np.random.default_rng(1)
    columns = {name: rng.normal(size=(4, count) if count > 1 else 4)
               for name, _, count in OCCUPANT_STATE_FIELDS}
    columns['sim_time'][1] = np.nan                 # NaN bits through both encoders
    stamps = np.array([0, 1, 10**9 + 7, 1_700_000_000_123_456_789])
    rows = layout.encode(stamps, **columns)
    for k in range(4):
        assert layout.message(int(stamps[k]), **{name: values[k] for name, values
                                                 in columns.items()}) == rows[k].tobytes()
    text = DefinitionSource().get(STATE).text
    encode = serialize_dynamic(STATE, text)[STATE]
    for k in range(4):
        message = {'header': {'stamp': dict(zip(('sec', 'nanosec'), divmod(int(stamps[k]),
                                                                             10**9))),
                              'frame_id': 'seat_frame'}}
        message.update({name: (values[k].tolist() if values.ndim > 1 else float(values[k]))
                        for name, values in columns.items()})
        assert rows[k].tobytes() == bytes(encode(message))
        decoded = TYPESTORE.deserialize_cdr(rows[k].tobytes(), STATE)
        assert np.array_equal(decoded.acceleration, columns['acceleration'][k])
        assert decoded.header.stamp.nanosec == int(stamps[k]) % 10**9


def test_fixed_layout_matches_rclpy_serialisation():
    OccupantState = occupant_msgs().OccupantState
    from rclpy.serialization import deserialize_message, serialize_message
    message = OccupantState()
    message.header.frame_id = 'seat'
    message.header.stamp.sec, message.header.stamp.nanosec = 12, 345
    message.sim_time = 1.5
    message.acceleration = [float(i) for i in range(6)]
    zeros = np.zeros((1, 6))
    row = HeaderedLayout('seat', OCCUPANT_STATE_FIELDS).encode(
        np.array([12 * 10**9 + 345]), sim_time=[1.5], seat_displacement=[0.0],
        seat_velocity=[0.0], seat_acceleration=[0.0], displacement=zeros, velocity=zeros,
        acceleration=np.arange(6.0)[None], relative_displacement=zeros)
    ours, theirs = row[0].tobytes(), serialize_message(message)
    assert deserialize_message(ours, OccupantState) == message
    padding = range(4 + 12 + len(b'seat\0'), 4 + 24)     # alignment bytes: rclpy leaves junk
    assert len(ours) == len(theirs)
    assert [b for i, b in enumerate(ours) if i not in padding] == \
        [b for i, b in enumerate(theirs) if i not in padding]


def test_open_chunk_is_written_by_flush(tmp_path):
    path = tmp_path / 'a.mcap'
    writer = Ros2McapWriter(path, chunk_size=1 << 20)
    channel = writer.add_topic('/x', 'sensor_msgs/msg/Imu')
    writer.write(channel, serialize(imu(1, 1.0)), 1)
    before = writer.bytes_written
    assert writer.open_chunk_counts() == {channel: 1}
    writer.flush()
    assert writer.bytes_written > before and writer.open_chunk_counts() == {}
    writer.abandon()
    assert path.read_bytes()[:8] == b'\x89MCAP0\r\n'
    assert struct.unpack_from('<B', path.read_bytes(), 8)[0] == 0x01     # header record


def test_the_live_state_bytes_are_the_message_of_the_same_values_refill_after_refill():
    """The node publishes OccupantState as StateBytes' bytes: each fill gives the message of
    its own values (absolute motion = relative + seat), not a mix with the previous fill."""
    OccupantState = occupant_msgs().OccupantState
    from rclpy.serialization import deserialize_message
    from seat_occupant_sim.ros.messages import StateBytes
    state = StateBytes('seat_frame')
    rng = np.random.default_rng(3)
    for stamp_ns in (5, 1_700_000_000_123_456_789):
        seat = tuple(rng.normal(size=3))
        relative, velocity, acceleration = rng.normal(size=(3, 6))
        decoded = deserialize_message(
            state.fill(stamp_ns, stamp_ns * 1e-9, seat, relative, velocity, acceleration),
            OccupantState)
        assert decoded.header.frame_id == 'seat_frame'
        assert (decoded.header.stamp.sec, decoded.header.stamp.nanosec) == divmod(stamp_ns,
                                                                                   10**9)
        assert decoded.sim_time == stamp_ns * 1e-9
        assert (decoded.seat_displacement, decoded.seat_velocity,
                decoded.seat_acceleration) == seat
        assert np.array_equal(decoded.displacement, relative + seat[0])
        assert np.array_equal(decoded.velocity, velocity + seat[1])
        assert np.array_equal(decoded.acceleration, acceleration)
        assert np.array_equal(decoded.relative_displacement, relative)
