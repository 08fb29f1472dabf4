"""Seat motion read from foreign logs (rosbags' writer), and every kind of bad log.

The reader is I/O only: raw readings as logged; what they mean and whether they could be real
is the engine's rule (SeatFrame, SampleCleaner), checked here through run_replay."""

import numpy as np
import pytest
from mcap.reader import make_reader

from seat_occupant_sim.bag.seat_log import SeatMotionError, join_payloads, read_seat_motion
from seat_occupant_sim.bag.writer import Ros2McapWriter
from seat_occupant_sim.model import model_from_options
from seat_occupant_sim.offline import run_replay
from test_bag_fixtures import (GRAVITY, T0_NS, TYPESTORE, accel_stamped, imu, imu_log,
                               seat_signal, serialize, write_foreign)


def _samples(log, **kwargs):
    """Stamps, the raw z reading and the blocks of one pass."""
    blocks = list(log.blocks(**kwargs))
    return (np.concatenate([b.t_ns for b in blocks]),
            np.concatenate([b.xyz[:, 2] for b in blocks]), blocks)


def test_imu_log_gives_header_stamps_and_raw_readings(tmp_path):
    log = read_seat_motion(imu_log(tmp_path / 'bag', count=3000))
    t, a, _ = _samples(log)
    assert np.array_equal(t, T0_NS + np.arange(3000) * 1_000_000)
    assert np.allclose(a, seat_signal(np.arange(3000)) + GRAVITY, atol=1e-12)
    assert log.topic == '/seat/imu' and log.type_name == 'sensor_msgs/msg/Imu'
    assert log.problems == [] and log.finalised
    assert log.stats.nominal_period_s == pytest.approx(1e-3)


def test_accel_stamped_log_other_axes_and_log_time(tmp_path):
    path = write_foreign(tmp_path / 'bag', {'/ride/accel': [
        (T0_NS + k * 2_000_000 + 7, accel_stamped(T0_NS + k * 2_000_000, 0.1 * k))
        for k in range(500)]})
    t, a, _ = _samples(read_seat_motion(path, time_source='log'))
    assert np.array_equal(t, T0_NS + np.arange(500) * 2_000_000 + 7)
    assert np.allclose(a, 0.1 * np.arange(500))


@pytest.mark.parametrize('little_endian', [True, False])
def test_every_frame_id_length_and_both_byte_orders_decode_like_rosbags(tmp_path,
                                                                        little_endian):
    messages = [imu(T0_NS + k * 10**6, 9.0 + k, frame_id='x' * (k % 11), x=k, y=-k)
                for k in range(40)]
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (T0_NS + k * 10**6, m) for k, m in enumerate(messages)]})
    if not little_endian:                          # rewrite the payloads big-endian in place
        data = bytearray(path.read_bytes())
        for m in messages:
            little = bytes(TYPESTORE.serialize_cdr(m, m.__msgtype__))
            big = bytes(TYPESTORE.serialize_cdr(m, m.__msgtype__, little_endian=False))
            at = data.find(little)
            data[at:at + len(big)] = big
        path.write_bytes(bytes(data))
    _, _, blocks = _samples(read_seat_motion(path))
    xyz = np.concatenate([b.xyz for b in blocks])
    for column, component in enumerate('xyz'):
        assert xyz[:, column].tolist() == [getattr(m.linear_acceleration, component)
                                           for m in messages]


def test_blocks_are_bounded_and_carry_log_times_and_payloads(tmp_path):
    path = imu_log(tmp_path / 'bag', count=2500, latency_ns=123)
    log = read_seat_motion(path, block_size=1000)
    t, _, blocks = _samples(log, keep_payloads=True)
    assert [len(b.t_ns) for b in blocks] == [1000, 1000, 500]
    assert all(np.array_equal(b.log_time_ns, b.t_ns + 123) for b in blocks)
    assert all(isinstance(b.payloads, np.ndarray) for b in blocks)     # one size: arrays
    payloads = [bytes(p) for b in blocks for p in b.payloads]
    with open(path, 'rb') as stream:
        originals = [m.data for _, _, m in make_reader(stream).iter_messages()]
    assert payloads == originals


def test_payloads_of_several_sizes_are_joined_as_bytes_in_order():
    rows = np.arange(12, dtype=np.uint8).reshape(3, 4)
    assert np.array_equal(join_payloads([rows[:1], rows[1:]]), rows)
    assert join_payloads([rows[:2], [b'xy'], rows[2:]]) == [
        bytes(rows[0]), bytes(rows[1]), b'xy', bytes(rows[2])]
    assert join_payloads([rows[:1], np.zeros((1, 2), np.uint8)]) == [bytes(rows[0]), bytes(2)]


def test_missing_topic_and_wrong_type_say_what_the_log_has(tmp_path):
    path = imu_log(tmp_path / 'bag', count=10)
    with pytest.raises(SeatMotionError, match=r'no topic /seat/accel; topics in the log: '
                                              r'/seat/imu \(sensor_msgs/msg/Imu\)'):
        read_seat_motion(path, topic='seat/accel')
    other = write_foreign(tmp_path / 'other', {'/seat/imu': [(T0_NS, TYPESTORE.types[
        'std_msgs/msg/String']('hello'))]})
    with pytest.raises(SeatMotionError, match='is std_msgs/msg/String .*must be CDR'):
        read_seat_motion(other, topic='/seat/imu')
    with pytest.raises(SeatMotionError, match='no sensor_msgs/msg/Imu, .*AccelStamped or .*'
                       'AccelWithCovarianceStamped topic'):
        read_seat_motion(other)


def test_not_an_mcap_file_is_a_clear_error(tmp_path):
    path = tmp_path / 'x.mcap'
    path.write_bytes(b'this is not a log at all' * 10)
    with pytest.raises(SeatMotionError, match='not an MCAP file'):
        list(read_seat_motion(path))
    with pytest.raises(SeatMotionError, match='no such file'):
        read_seat_motion(tmp_path / 'missing.mcap')


def test_truncated_log_reads_every_complete_chunk(tmp_path):
    path = imu_log(tmp_path / 'bag', count=20000)            # rosbags: 1 MiB chunks
    whole = path.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(whole[:int(len(whole) * 0.7)])
    log = read_seat_motion(cut)
    t, a, _ = _samples(log)
    assert 0 < len(t) < 20000
    assert np.array_equal(t, T0_NS + np.arange(len(t)) * 1_000_000)    # a clean prefix
    assert np.allclose(a, seat_signal(np.arange(len(t))) + GRAVITY)
    assert not log.finalised
    assert any('cut off' in p for p in log.problems), log.problems


def _damage_second_chunk(path, size=64):
    """Zero ``size`` bytes in the middle of the second chunk; returns its index record."""
    data = bytearray(path.read_bytes())
    with open(path, 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) >= 3
    middle = chunks[1]
    at = middle.chunk_start_offset + middle.chunk_length // 2
    data[at:at + size] = bytes(size)
    path.write_bytes(bytes(data))
    return middle


def test_damaged_chunk_without_crc_keeps_the_records_before_the_damage(tmp_path):
    path = imu_log(tmp_path / 'bag', count=20000)             # rosbags: no chunk CRC
    middle = _damage_second_chunk(path)
    log = read_seat_motion(path)
    t, a, _ = _samples(log)
    index = (t - T0_NS) // 1_000_000
    assert any('malformed record' in p for p in log.problems), log.problems
    assert t[-1] == T0_NS + 19999 * 1_000_000                  # read on past the damage
    assert 0 < 20000 - len(t) < (middle.message_end_time - middle.message_start_time) // 10**6
    assert np.allclose(a, seat_signal(index) + GRAVITY)        # nothing garbled got through


def test_damaged_compressed_chunk_is_skipped_whole(tmp_path):
    stamps = T0_NS + np.arange(20000, dtype=np.int64) * 1_000_000
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (int(s), imu(int(s), GRAVITY + k)) for k, s in enumerate(stamps)]}, compression=True)
    middle = _damage_second_chunk(path)
    log = read_seat_motion(path)
    t, a, _ = _samples(log)
    assert any('skipped a damaged chunk' in p for p in log.problems), log.problems
    lost = (middle.message_end_time - middle.message_start_time) // 10**6 + 1
    assert len(t) == 20000 - lost and t[-1] == stamps[-1]
    assert np.allclose(a - GRAVITY, (t - T0_NS) // 1_000_000)


def test_chunk_crc_mismatch_is_detected(tmp_path):
    path = tmp_path / 'own.mcap'
    with Ros2McapWriter(path, chunk_size=4096, compression='none') as writer:
        channel = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
        for k in range(2000):
            writer.write(channel, serialize(imu(T0_NS + k * 10**6, GRAVITY + 1.0)),
                         T0_NS + k * 10**6)
    data = bytearray(path.read_bytes())
    at = data.find(serialize(imu(T0_NS + 1000 * 10**6, GRAVITY + 1.0)))
    data[at + 100] ^= 0xFF                                     # one bit pattern in a payload
    path.write_bytes(bytes(data))
    log = read_seat_motion(path)
    t, _, _ = _samples(log)
    assert any('CRC mismatch' in p for p in log.problems), log.problems
    assert 1900 < len(t) < 2000


def test_gaps_are_counted_and_the_engine_drops_repeated_backwards_and_non_finite(tmp_path):
    stamps = list(range(100)) + [99, 98] + list(range(150, 200)) + [199]
    values = [1.0] * len(stamps)
    values[10] = float('nan')
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (T0_NS + k * 10**6, imu(T0_NS + s * 10**6, GRAVITY + v))
        for k, (s, v) in enumerate(zip(stamps, values))]})
    log = read_seat_motion(path)
    t, a, _ = _samples(log)
    assert np.array_equal(t, T0_NS + np.array(stamps) * 10**6)   # read as logged
    assert np.isnan(a[10])
    assert log.stats.gaps == 1 and log.stats.largest_gap_s == pytest.approx(0.051)
    assert log.problems == ['1 gaps longer than 3 sample periods (e.g. 0.051 s before '
                            't=0.1500 s)']
    summary = run_replay(path, *model_from_options({}), axis='z')
    assert summary.samples == 100 - 1 + 50
    text = ' | '.join(summary.problems)
    for phrase in ('dropped 2 samples with a duplicated stamp (the first was kept) (e.g. row '
                   '100 at t=0.0990 s; row 152 at t=0.1990 s)',
                   'dropped 1 sample with a stamp older than an earlier sample (e.g. row 101',
                   'dropped 1 sample with non-finite acceleration (e.g. row 10 at t=0.0100 s)',
                   '1 gaps longer than 3 sample periods'):
        assert phrase in text, text


def test_zero_header_stamps_fall_back_to_log_time(tmp_path):
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (T0_NS + k * 10**6, imu(0, GRAVITY)) for k in range(30)]})
    log = read_seat_motion(path)
    t, _, _ = _samples(log)
    assert np.array_equal(t, T0_NS + np.arange(30) * 10**6)
    assert any('header stamps are zero' in p for p in log.problems)


def test_without_a_summary_the_topic_is_chosen_while_streaming(tmp_path):
    path = write_foreign(tmp_path / 'bag', {
        '/other/imu': [(T0_NS + k * 10**6, imu(T0_NS + k * 10**6, 1.0)) for k in range(5)],
        '/seat/imu': [(T0_NS + k * 10**6, imu(T0_NS + k * 10**6, GRAVITY + k))
                      for k in range(2000)]})
    data = path.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:-200])                               # summary and footer gone
    log = read_seat_motion(cut, topic='seat/imu')
    assert log.topic is None                                   # not known before reading
    _, a, _ = _samples(log)
    assert log.topic == '/seat/imu' and np.allclose(a - GRAVITY, np.arange(2000))
    chosen = read_seat_motion(path)
    _samples(chosen)
    assert chosen.topic == '/seat/imu'
    assert any('several seat-motion topics' in p for p in chosen.problems)


def test_gravity_hint_when_the_log_seems_gravity_free(tmp_path):
    path = write_foreign(tmp_path / 'bag', {'/seat/imu': [
        (T0_NS + k * 10**6, imu(T0_NS + k * 10**6, 0.01 * k)) for k in range(100)]})
    summary = run_replay(path, *model_from_options({}), axis='z')
    assert any('gravity-free already' in p for p in summary.problems), summary.problems
