"""``seat-occupant comfort`` on CSV input: seat figures, JSON shape, one-line errors."""

import json
import math

import numpy as np
import pytest

from helpers.cli import run_comfort
from seat_occupant_sim.comfort import evaluate


@pytest.fixture
def csv_file(tmp_path):
    fs = 500.0
    t = np.arange(round(20 * fs)) / fs
    seat = 1.2 * np.sin(2 * math.pi * 4.0 * t) + 0.3 * np.sin(2 * math.pi * 11.0 * t)
    path = tmp_path / 'ride.csv'
    rows = np.column_stack([t, seat / 9.80665, seat])
    np.savetxt(path, rows, delimiter=',', header='time, az_g, az', comments='', fmt='%.17g')
    return path, seat, fs


def test_csv_seat_only_json(csv_file, capsys):
    path, seat, fs = csv_file
    code, out, err = run_comfort(['--csv', str(path), '--column', 'az', '--rate', str(fs),
                          '--weighting', 'Wk,Wd', '--seat-only', '--json'], capsys)
    assert code == 0 and err == ''
    data = json.loads(out)
    assert set(data['locations']) == {'seat'}
    for weighting in ('Wk', 'Wd'):
        expected = evaluate(seat, fs, weighting)
        entry = data['locations']['seat'][weighting]
        for key in ('a_w', 'mtvv', 'vdv', 'crest_factor'):
            assert entry[key] == pytest.approx(getattr(expected, key), rel=1e-9)
        assert entry['comfort'] == list(expected.comfort)


def test_csv_scale_and_text(csv_file, capsys):
    path, seat, fs = csv_file
    code, out, _ = run_comfort(['--csv', str(path), '--column', 'az_g', '--rate', str(fs),
                        '--scale', '9.80665', '--seat-only', '--settle', '5'], capsys)
    assert code == 0
    expected = evaluate(seat, fs, 'Wk', settle_s=5.0)
    assert 'seat' in out and f'{expected.a_w:.3f}' in out and f'{expected.vdv:.3f}' in out
    assert 'filter: Wk at 500 Hz' in out


@pytest.mark.parametrize('argv, message', [
    (['--column', 'az', '--rate', '100', '--seat-only'], 'too low for Wk'),
    (['--column', 'nope', '--rate', '500', '--seat-only'], "no column 'nope'"),
    (['--column', 'az', '--rate', '500', '--weighting', 'Wq'], 'unknown weighting Wq'),
    (['--column', 'az', '--seat-only'], '--csv needs --column NAME and --rate HZ'),
    (['--column', 'az', '--rate', '500', '--topic', '/seat'], '--topic is for a log'),
])
def test_errors_are_one_line(csv_file, capsys, argv, message):
    path, _, _ = csv_file
    code, out, err = run_comfort(['--csv', str(path), *argv], capsys)
    assert code == 2 and out == ''
    assert err.count('\n') == 1 and message in err and err.startswith('seat-occupant comfort:')


def test_needs_exactly_one_input(csv_file, capsys):
    path, _, _ = csv_file
    code, _, err = run_comfort([], capsys)
    assert code == 2 and 'either a log or --csv' in err
    code, _, err = run_comfort([str(path), '--csv', str(path)], capsys)
    assert code == 2 and 'either a log or --csv' in err


def test_bad_csv_values(tmp_path, capsys):
    path = tmp_path / 'bad.csv'
    path.write_text('az\n0.1\nnan\n0.3\n')
    code, _, err = run_comfort(['--csv', str(path), '--column', 'az', '--rate', '500', '--seat-only'],
                       capsys)
    assert code == 2 and 'NaN' in err
