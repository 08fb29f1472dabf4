"""The recorder's writer thread: exact drop accounting, and full or unwritable disks."""

import subprocess
import sys
import textwrap

from seat_occupant_sim.bag.queued_writer import QueuedWriter
from seat_occupant_sim.bag.seat_log import read_seat_motion
from helpers.processes import run_with_file_size_limit
from test_bag_fixtures import GRAVITY, REPO, T0_NS, imu, serialize

PAYLOAD = serialize(imu(T0_NS, GRAVITY))


def _balanced(status) -> bool:
    """After close: every message handed over was written or dropped, in total and per topic."""
    return status.pending == 0 and status.received == status.written + status.dropped and all(
        t.received == t.written + t.dropped_queue_full + t.dropped_write_error
        for t in status.topics)


def test_everything_submitted_is_written_and_finalised(tmp_path):
    writer = QueuedWriter(tmp_path / 'a.mcap', chunk_size=8192)
    key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
    for k in range(5000):
        assert writer.submit(key, PAYLOAD, T0_NS + k * 10**6)
    status = writer.close()
    assert (status.state, status.error) == ('closed', None)
    assert (status.received, status.written, status.dropped) == (5000, 5000, 0)
    assert _balanced(status)
    log = read_seat_motion(tmp_path / 'a.mcap', time_source='log')
    assert sum(len(t) for t, _ in log) == 5000 and log.finalised


def test_a_full_queue_drops_and_counts_instead_of_blocking(tmp_path):
    writer = QueuedWriter(tmp_path / 'a.mcap', chunk_size=8192, capacity=100)
    key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
    accepted = sum(writer.submit(key, PAYLOAD, T0_NS + k) for k in range(20000))
    status = writer.close()
    assert status.dropped_queue_full == 20000 - accepted > 0
    assert status.written == accepted and _balanced(status)
    assert status.queue_high_water <= 100


def test_a_disk_that_is_full_from_the_start_is_reported_and_counted():
    writer = QueuedWriter('/dev/full', chunk_size=4096, overwrite=True)
    key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
    for k in range(300):
        writer.submit(key, PAYLOAD, T0_NS + k)
    status = writer.close()
    assert status.state == 'error' and 'No space left on device' in status.error
    assert (status.written, status.dropped_write_error) == (0, 300) and _balanced(status)


def test_an_unwritable_directory_is_reported(tmp_path):
    writer = QueuedWriter(tmp_path / 'missing' / 'a.mcap', chunk_size=4096)
    key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
    writer.submit(key, PAYLOAD, T0_NS)
    status = writer.close()
    assert status.state == 'error' and 'No such file or directory' in status.error
    assert status.dropped_write_error == 1


def test_disk_full_in_mid_recording_keeps_the_chunks_written_before(tmp_path):
    """A file-size limit stands in for a full disk: writes past it fail with EFBIG."""
    script = textwrap.dedent(f'''
        import sys
        sys.path.insert(0, {str(REPO)!r}); sys.path.insert(0, {str(REPO / 'test')!r})
        from seat_occupant_sim.bag.queued_writer import QueuedWriter
        from test_bag_fixtures import GRAVITY, T0_NS, imu, serialize
        payload = serialize(imu(T0_NS, GRAVITY))
        writer = QueuedWriter(sys.argv[1], chunk_size=4096, compression='none')
        key = writer.add_topic('/seat/imu', 'sensor_msgs/msg/Imu')
        for k in range(3000):
            writer.submit(key, payload, T0_NS + k * 10**6)
        s = writer.close()
        print(s.state, s.received, s.written, s.dropped_write_error, s.pending)
        print(s.error)
    ''')
    limit = 200_000
    path = tmp_path / 'a.mcap'
    done = run_with_file_size_limit(script, path, limit)
    assert done.returncode == 0, done.stderr
    counts, error = done.stdout.splitlines()
    state, received, written, dropped, pending = counts.split()
    assert state == 'error' and 'File too large' in error
    assert int(received) == int(written) + int(dropped) == 3000 and int(pending) == 0
    assert 0 < int(written) < 3000
    log = read_seat_motion(path, time_source='log')
    assert sum(len(t) for t, _ in log) == int(written)      # exactly the chunks on disk
    assert not log.finalised and path.stat().st_size <= limit


def _mount_namespace_with_tmpfs(disk) -> bool:
    """Whether this machine lets an unprivileged-looking test mount a tmpfs of its own (root
    with CAP_SYS_ADMIN: a container may not)."""
    probe = subprocess.run(['unshare', '-m', '--propagation', 'private', 'sh', '-c',
                            f'mount -t tmpfs -o size=64k tmpfs {disk}'], capture_output=True)
    return probe.returncode == 0


def test_a_full_disk_is_reported_and_a_bag_resumes_in_a_new_file_when_space_is_back(tmp_path):
    """A real ENOSPC: a 1 MiB tmpfs in a mount namespace of the writing process, filled and
    freed by it while recording."""
    import json
    import pytest
    import yaml
    from rosbags.highlevel import AnyReader
    from seat_occupant_sim.bag.scan import read_summary
    disk = tmp_path / 'disk'
    disk.mkdir()
    if not _mount_namespace_with_tmpfs(disk):
        pytest.skip('no mount namespace with a tmpfs here (needs CAP_SYS_ADMIN)')
    script = REPO / 'test' / 'helpers' / 'full_disk.py'
    result = subprocess.run(
        ['unshare', '-m', '--propagation', 'private', 'sh', '-c',
         f'mount -t tmpfs -o size=1m tmpfs "$1" && exec "$2" "$3" "$1" "$4"', 'sh',
         str(disk), sys.executable, str(script), str(tmp_path)],
        cwd=REPO, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads(result.stdout.splitlines()[-1])
    assert 'No space left on device' in report['error']
    assert report['last_error'] == report['error'] and report['resumed'] >= 1
    assert report['state'] == 'closed' and report['dropped_write_error'] > 0
    assert report['received'] == report['written'] + report['dropped_write_error']
    bag = tmp_path / 'bag'
    files = sorted(p.name for p in bag.glob('*.mcap'))
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert sorted(info['relative_file_paths']) == files and len(files) >= 2
    assert all(read_summary(bag / name) is not None for name in files), \
        'the file cut off by the full disk was finalised once space was back'
    with AnyReader([bag]) as reader:
        z = [reader.deserialize(raw, c.msgtype).linear_acceleration.z
             for c, _, raw in reader.messages()]
    assert len(z) == report['written'] == info['message_count']
    assert z[0] == 0.0 and z[-1] == report['received'] - 1, 'first and last are recorded'
    assert all(b > a for a, b in zip(z, z[1:]))
    assert report['received'] - len(z) == report['dropped_write_error']
