"""The seat-occupant sweep / response / modes command line: its CSV is a contract."""

import csv

import numpy as np
import pytest

from helpers.reference_model import linear_ratios
from seat_occupant_sim.cli import main
from seat_occupant_sim.cli.model_commands import parse_freqs
from seat_occupant_sim.model import BODY_NAMES, model_from_options, run_sweep

HEADER = 'frequency_hz,head,back,torso,thorax,diaphragm,abdomen'


def read(path):
    with open(path) as f:
        return list(csv.reader(f))


def test_sweep_csv_matches_the_library(tmp_path):
    out = tmp_path / 'sweep.csv'
    assert main(['sweep', '--freqs', '4:6:1', '--no-heart', '--csv', str(out)]) == 0
    rows = read(out)
    assert ','.join(rows[0]) == HEADER
    params, integration = model_from_options({'model.heartbeat.enabled': False,
                                              'model.diaphragm.enabled': False})
    expected = run_sweep(params, integration, [4.0, 5.0, 6.0]).peak
    assert [float(r[0]) for r in rows[1:]] == [4.0, 5.0, 6.0]
    assert np.allclose([[float(v) for v in r[1:]] for r in rows[1:]], expected, atol=1e-6)


def test_fundamental_adds_phase_columns_and_plot_is_written(tmp_path, capsys):
    plot = tmp_path / 'sweep.png'
    assert main(['sweep', '--freqs', '2,8', '--ratio', 'fundamental', '--friction', 'karnopp',
                 '--thorax-anchor', 'back', '--plot', str(plot)]) == 0
    captured = capsys.readouterr()
    lines = captured.out.strip().splitlines()
    assert lines[0] == HEADER + ',' + ','.join(f'{b}_phase_deg' for b in BODY_NAMES)
    assert len(lines) == 3
    assert 'sweep' in captured.err                         # the progress bar
    assert plot.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and plot.stat().st_size > 20000


def test_response_gives_the_exact_linear_ratios(tmp_path):
    """Against the linear model solved here from the specification (helpers.reference_model):
    measured within 5.05e-7, the CSV's six decimals (5e-7) and the preset's SI coefficients
    rounded to seven digits; held at 1e-6."""
    out = tmp_path / 'response.csv'
    assert main(['response', '--freqs', '1:30:1', '--csv', str(out)]) == 0
    rows = read(out)
    assert ','.join(rows[0]) == HEADER and len(rows) == 31
    table = np.array([[float(v) for v in row] for row in rows[1:]])
    assert table[:, 0].tolist() == list(range(1, 31))
    np.testing.assert_allclose(table[:, 1:], linear_ratios(table[:, 0]), rtol=0, atol=1e-6)
    assert main(['response', '--preset', 'muksian_nash_1974']) == 2


def test_modes_prints_a_table(capsys):
    assert main(['modes', '--preset', 'muksian_nash_1974_linear']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1].split()[:3] == ['mode', 'f_n', 'Hz']
    assert [line.split()[0] for line in out[2:8]] == ['1', '2', '3', '4', '5', '6']


def test_bad_input_is_refused_with_a_message(capsys, tmp_path):
    assert main(['sweep', '--preset', 'nobody', '--freqs', '5']) == 2
    assert 'model.preset' in capsys.readouterr().err
    assert main(['sweep', '--dt', '1', '--freqs', '5']) == 2
    assert 'integration.dt' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(['sweep', '--freqs', '30:1:1'])
    with pytest.raises(SystemExit):
        main(['sweep', '--config', str(tmp_path / 'a.yaml'), '--preset', 'muksian_nash_1974'])


def test_freqs_syntax():
    assert parse_freqs('1:30:1') == [float(f) for f in range(1, 31)]
    assert parse_freqs('0.5:2:0.5') == [0.5, 1.0, 1.5, 2.0]
    assert parse_freqs('3') == [3.0] and parse_freqs('1,5,12') == [1.0, 5.0, 12.0]


def test_sweep_plot_draws_the_iso5982_curve_on_request(tmp_path, capsys):
    args = ['sweep', '--freqs', '3,6', '--no-heart']
    assert main(args + ['--iso5982']) == 2
    assert '--iso5982 is drawn on the --plot figure' in capsys.readouterr().err
    plain, iso = tmp_path / 'plain.png', tmp_path / 'iso.png'
    assert main(args + ['--plot', str(plain)]) == 0
    assert main(args + ['--plot', str(iso), '--iso5982']) == 0
    from matplotlib.image import imread
    a, b = imread(plain), imread(iso)
    assert a.shape == b.shape
    dark = (b[..., :3].max(axis=2) < 0.5) & (a[..., :3].max(axis=2) > 0.9)
    assert dark.sum() > 500, 'a dark curve where the plain plot is white'


def _table(text):
    rows = [line.split(',') for line in text.strip().splitlines() if not line.startswith('#')]
    assert ','.join(rows[0]) == HEADER
    return np.array([[float(v) for v in row[1:]] for row in rows[1:]])


def test_sweep_with_tanh_and_no_dt_takes_its_stable_step_and_gives_the_reference_rows(capsys):
    from test_model_experiment import REFERENCE, TANH_ROWS_ATOL
    assert main(['sweep', '--friction', 'tanh', '--no-heart', '--freqs', '1,5,12']) == 0
    captured = capsys.readouterr()
    assert np.allclose(_table(captured.out), list(REFERENCE.values()), rtol=0,
                       atol=TANH_ROWS_ATOL)
    assert 'integration step: 1.25e-05 s' in captured.err and 'warning' not in captured.err


def test_sweep_with_signum_agrees_with_karnopp(capsys):
    assert main(['sweep', '--friction', 'signum', '--no-heart', '--freqs', '5,10,15']) == 0
    signum = _table(capsys.readouterr().out)
    assert main(['sweep', '--no-heart', '--freqs', '5,10,15']) == 0
    karnopp = _table(capsys.readouterr().out)
    assert np.abs(signum / karnopp - 1).max() < 0.02


def test_an_unstable_step_is_refused_unless_asked_for_and_then_marked(tmp_path, capsys):
    assert main(['sweep', '--friction', 'tanh', '--dt', '1e-4', '--freqs', '5']) == 2
    err = capsys.readouterr().err
    assert 'tanh is stiff' in err and '1.49e-05 s' in err and '--allow-unstable' in err
    out, plot = tmp_path / 'unstable.csv', tmp_path / 'unstable.svg'
    assert main(['sweep', '--friction', 'signum', '--dt', '1e-4', '--allow-unstable', '--no-heart',
                 '--freqs', '5,6', '--csv', str(out), '--plot', str(plot)]) == 0
    assert 'UNSTABLE STEP' in plot.read_text()       # the title (SVG keeps it as a comment)
    lines = out.read_text().splitlines()
    assert lines[0].startswith('# UNSTABLE STEP') and 'signum' in lines[0]
    assert lines[1] == HEADER and len(lines) == 4
    assert 'UNSTABLE STEP' in capsys.readouterr().err
