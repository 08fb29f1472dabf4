"""Fleet rating on a real two-process Dask LocalCluster over foreign logs (rosbags' writer:
MCAP and sqlite3 bag folders, split files, loose .mcap and .db3 files): the table against
``replay --json`` of each log, failed logs as rows, re-runs that skip."""

import fcntl
import json
import math
import os
import pty
import select
import shutil
import signal
import struct
import subprocess
import sys
import termios
import time

import numpy as np
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
import pytest

from seat_occupant_sim.cli import main as cli
from seat_occupant_sim.fleet import table
from seat_occupant_sim.fleet.cluster import fleet_client
from seat_occupant_sim.fleet.logs import find_logs
from seat_occupant_sim.model import BODY_NAMES
from helpers.processes import REPO
from test_bag_any_log import drive, split_bag, write_bag
from test_bag_fixtures import GRAVITY, T0_NS, TYPESTORE, imu, imu_log, write_foreign

BODIES = BODY_NAMES
FIGURES = ('a_w', 'vdv', 'mtvv', 'crest_factor')


def _imu_bag(directory, count, amplitude, hz):
    k = np.arange(count)
    values = amplitude * np.sin(2 * np.pi * hz * k * 1e-3) + GRAVITY
    return write_foreign(directory, {'/seat/imu': [(T0_NS + int(i) * 10**6,
                                                    imu(T0_NS + int(i) * 10**6, float(v)))
                                                   for i, v in zip(k, values)]})


@pytest.fixture(scope='module')
def fleet(tmp_path_factory):
    """Good logs: three MCAP bag folders (two nested), a sqlite3 bag folder, a bag folder of
    two split MCAP files, a loose .db3 file; bad: a corrupt .mcap, a bag without seat topic;
    and a text file that is no log."""
    root, parts = tmp_path_factory.mktemp('fleet'), tmp_path_factory.mktemp('parts')
    sqlite_bag, _ = write_bag(root / 'campaign' / 'drive_d', drive(0, 3100), 'sqlite3')  # 2 s: vertical
    _, db3 = write_bag(parts / 'loose', drive(0, 2200), 'sqlite3')
    (root / 'loose').mkdir()
    loose_db3 = shutil.move(db3, root / 'loose' / 'drive_e.db3')
    split = shutil.move(split_bag(parts, 'mcap', [drive(0, 1200), drive(1200, 1400)]),
                        root / 'split_drive')
    good = [imu_log(root / 'drive_a', count=3000).parent,
            _imu_bag(root / 'campaign' / 'drive_b', 2500, 1.0, 8.0).parent,
            _imu_bag(root / 'campaign' / 'drive_c', 4000, 3.0, 4.0).parent,
            sqlite_bag, loose_db3, split]
    corrupt = root / 'campaign' / 'corrupt.mcap'
    corrupt.write_bytes(good[0].joinpath('drive_a.mcap').read_bytes()[:3000][::-1])
    string = TYPESTORE.types['std_msgs/msg/String']
    no_seat = write_foreign(root / 'chatter', {'/chatter': [(T0_NS + i * 10**6, string(f'{i}'))
                                                            for i in range(50)]}).parent
    (root / 'campaign' / 'notes.txt').write_text('not a log')
    return root, good, corrupt, no_seat


@pytest.fixture(scope='module')
def client():
    """One cluster for the module: two worker processes, loopback, as the command makes it."""
    with fleet_client(workers=2) as client:
        yield client


def test_folders_are_searched_for_bags_and_logs(fleet):
    root, good, corrupt, no_seat = fleet
    assert [log.path for log in find_logs([root])] == sorted(map(str, [*good, corrupt, no_seat]))
    assert [log.path for log in find_logs([good[0], good[0] / 'metadata.yaml'])] == [
        str(good[0]), str(good[0] / 'metadata.yaml')]         # named files are logs as given
    with pytest.raises(FileNotFoundError):
        find_logs([root / 'nothing'])


def _replay_json(path, capsys):
    """``seat-occupant replay --json`` of one log."""
    assert cli(['replay', str(path), '--json', '--no-progress']) == 0
    return json.loads(capsys.readouterr().out)


def test_table_is_the_replay_of_each_log_and_a_rerun_skips(fleet, client, tmp_path, capsys):
    root, good, corrupt, no_seat = fleet
    out, csv, plot = tmp_path / 'r.parquet', tmp_path / 'r.csv', tmp_path / 'f.png'
    args = ['fleet', str(root), '--out', str(out), '--scheduler', client.scheduler.address,
            '--no-progress']
    assert cli([*args, '--csv', str(csv), '--plot', str(plot), '--json']) == 0
    printed, err = capsys.readouterr()
    assert 'rated 8 logs (2 without figures), skipped 0' in err
    rows = {row['path']: row for row in pq.read_table(out).to_pylist()}
    assert list(pq.read_table(out).schema.names) == list(table.NAMES)
    assert pa_csv.read_csv(csv).schema.names == list(table.NAMES)
    assert json.loads(printed) == [_nulls(row) for row in pq.read_table(out).to_pylist()]
    assert plot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    for path in good:
        row, summary = rows[str(path)], _replay_json(path, capsys)
        assert row['status'] == 'ok' and row['error'] is None
        assert (row['topic'], row['type'], row['samples'], row['duration_s']) == (
            summary['topic'], summary['type'], summary['samples'], summary['log_duration_s'])
        assert row['input_rate_hz'] == summary['comfort']['sample_rates_hz']['seat'] == 1000.0
        assert (row['seat_peak_m_s2'], row['seat_rms_m_s2']) == (summary['seat_peak_m_s2'],
                                                                 summary['seat_rms_m_s2'])
        for body in BODIES:
            assert row[f'{body}_peak_ar'] == summary['peak_ratio'][body]
            assert row[f'{body}_rms_ar'] == summary['rms_ratio'][body]
        locations = summary['comfort']['locations']
        # sensors on the seat surface (input.mounting seat): no floor, no seat
        slots = [slot for slot in table.COMFORT_SLOTS if slot[0] != 'floor']
        assert [(loc, w) for loc in locations for w in locations[loc]] == [
            (loc, w) for loc, w, _ in slots]
        assert row['comfort_floor_Wk_a_w'] is None and row['seat_preset'] is None
        assert row['seat_SEAT_percent'] is None
        for location, weighting, tag in slots:
            figures = locations[location][weighting]
            prefix = table.comfort_column(location, tag, '')
            for figure in FIGURES:
                assert row[prefix + figure] == figures[figure]
            assert row[prefix + 'class'] == (' / '.join(figures['comfort']) or None)
        assert row['problems'] == '\n'.join(summary['problems'])
        assert row['problem_count'] == len(summary['problems'])
    assert len({rows[str(p)]['comfort_head_Wk_vdv'] for p in good}) == 6   # six drives
    for path, status, reason in ((corrupt, 'unreadable', 'SeatMotionError'),
                                 (no_seat, 'no_seat_topic', 'topics in the log: /chatter')):
        row = rows[str(path)]
        assert row['status'] == status and reason in row['error'], row['error']
        assert all(row[name] is None for name in table.NAMES
                   if name.endswith(('_ar', '_a_w', '_class')) or name == 'samples')
    before = pq.read_table(out).to_pylist()

    assert cli(args) == 0                                       # nothing changed: skip all
    assert 'rated 0 logs (0 without figures), skipped 8' in capsys.readouterr().err
    assert pq.read_table(out).to_pylist() == before

    stamp = good[1] / 'metadata.yaml'
    os.utime(stamp, ns=(stamp.stat().st_atime_ns, stamp.stat().st_mtime_ns + 10**9))
    assert cli(args) == 0                                       # one bag touched: that one
    assert 'rated 1 logs (0 without figures), skipped 7' in capsys.readouterr().err
    after = {row['path']: row for row in pq.read_table(out).to_pylist()}
    assert after[str(good[1])]['mtime_ns'] == stamp.stat().st_mtime_ns
    assert after[str(good[0])] == rows[str(good[0])]


def test_workers_were_warmed_once_and_compiled_nothing_per_log(fleet, client, tmp_path, capsys):
    root, good, _, _ = fleet
    assert cli(['fleet', str(good[0]), str(good[2]), '--out', str(tmp_path / 'r.parquet'),
                '--scheduler', client.scheduler.address, '--no-progress', '--force']) == 0
    capsys.readouterr()

    def compiled(dask_worker):
        from seat_occupant_sim.model import aot, kernels
        return ('seat-occupant-warm-up' in dask_worker.plugins, aot.status() == 'aot',
                len(kernels.advance.signatures))

    workers = list(client.run(compiled).values())
    assert len(workers) == 2 and all(warmed for warmed, _, _ in workers)
    # With the AOT module current nothing is JIT-compiled at all; without it, once a worker.
    assert all(signatures == (0 if ahead else 1) for _, ahead, signatures in workers)


def test_local_workers_run_with_the_fleet_settings(client):
    """No malloc tuning from dask (it made each log cost 60 % more CPU), no profiler."""
    def settings(dask_worker):
        import dask
        return (os.environ.get('MALLOC_TRIM_THRESHOLD_'),
                dask.config.get('distributed.worker.profile.enabled'),
                dask.config.get('distributed.admin.tick.interval'))

    expected = (os.environ.get('MALLOC_TRIM_THRESHOLD_'), False, '200ms')   # a user's own: kept
    assert list(client.run(settings).values()) == [expected, expected]


def _nulls(row):
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v
            for k, v in row.items()}


def test_column_page_is_current():
    result = subprocess.run([sys.executable, 'tools/gen_fleet_docs.py', '--check'], cwd=REPO)
    assert result.returncode == 0, 'docs/fleet.md is stale: run tools/gen_fleet_docs.py'



def _read_until(fd: int, marker: bytes, timeout_s: float) -> bytes:
    """What a terminal shows up to ``marker`` (b'' if the writer is gone or time is up)."""
    seen, deadline = b'', time.monotonic() + timeout_s
    while marker not in seen and time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], 0.5)
        if ready:
            try:
                chunk = os.read(fd, 4096)
            except OSError:                     # the other end closed: the command ended
                break
            if not chunk:
                break
            seen += chunk
    return seen


def test_sigterm_stops_the_fleet_with_the_logs_rated_so_far_in_the_table(tmp_path):
    """SIGTERM once the first log is rated, while the second still is, one worker (timeout,
    systemd, docker stop): the table is written with the row done, and the command exits
    128 + 15 saying so. Its progress bar (stderr on a terminal) says when a log is done."""
    paths = []
    for name in ('drive_a', 'drive_b'):                 # 40 minutes at 100 Hz each
        t = np.arange(240_000) / 100.0
        paths.append(tmp_path / f'{name}.csv')
        np.savetxt(paths[-1], np.column_stack((t, GRAVITY + np.sin(2 * np.pi * 3.0 * t))),
                   delimiter=',', header='t,az', comments='', fmt='%.6f')
    out = tmp_path / 'rows.parquet'
    terminal, its_end = pty.openpty()
    fcntl.ioctl(its_end, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 100, 0, 0))  # tqdm draws
    fleet_run = subprocess.Popen([sys.executable, '-m', 'seat_occupant_sim.cli', 'fleet',
                                  *map(str, paths), '--out', str(out), '--column', 'az',
                                  '--rate', '100', '--workers', '1'],
                                 cwd=REPO, stdout=subprocess.DEVNULL, stderr=its_end)
    os.close(its_end)
    try:
        shown = _read_until(terminal, b'1/2', 300)
        assert b'1/2' in shown, shown[-500:]
        fleet_run.send_signal(signal.SIGTERM)
        shown += _read_until(terminal, b'rated so far are in', 120)
        fleet_run.wait(timeout=120)
    finally:
        fleet_run.kill()
        os.close(terminal)
    assert fleet_run.returncode == 128 + signal.SIGTERM, shown[-1000:]
    assert b'stopped (SIGTERM); the logs rated so far are in' in shown
    rated = pq.read_table(out).column('path').to_pylist()
    assert len(rated) == 1 and rated[0] in map(str, paths)
