"""``seat-occupant predict``: CSV columns as candidates, the core's figures, one-line errors."""

import json
import math

import numpy as np
import pytest

from helpers.cli import run_predict
from seat_occupant_sim.model import load_config_file
from seat_occupant_sim.prediction import predict_comfort

RATE = 100.0


@pytest.fixture
def csv_file(tmp_path):
    t = np.arange(501) / RATE
    rough = 1.5 * np.sin(2 * math.pi * 4.0 * t)
    smooth = 0.3 * np.sin(2 * math.pi * 1.5 * t)
    path = tmp_path / 'candidates.csv'
    np.savetxt(path, np.column_stack([t, rough / 9.80665, smooth / 9.80665]), delimiter=',',
               header='time,rough,smooth', comments='', fmt='%.17g')
    return path, np.stack([rough, smooth])


def test_json_holds_what_the_core_predicts(csv_file, capsys):
    path, seats = csv_file
    code, out, err = run_predict(['--csv', str(path), '--column', 'rough,smooth', '--rate',
                                  str(RATE), '--scale', '9.80665', '--json'], capsys)
    assert code == 0 and err == ''
    data = json.loads(out)
    expected = predict_comfort(seats, RATE, *load_config_file('config/occupant.yaml'))
    assert data['analysis_rate_hz'] == pytest.approx(expected.analysis_rate_hz)
    assert [c['column'] for c in data['candidates']] == ['rough', 'smooth']
    for entry, core in zip(data['candidates'], expected.candidates):
        assert entry['peak_ratio']['head'] == pytest.approx(core.peak_ratio[0], rel=1e-6)
        assert entry['comfort']['head']['a_w'] == pytest.approx(core.comfort['head'].a_w,
                                                                rel=1e-6)
    rough, smooth = data['candidates']
    assert rough['comfort']['head']['a_w'] > 3 * smooth['comfort']['head']['a_w']


def test_text_names_each_candidate(csv_file, capsys):
    path, _ = csv_file
    code, out, _ = run_predict(['--csv', str(path), '--column', 'rough', '--rate', '100'],
                               capsys)
    assert code == 0 and out.startswith('Predicted occupant response')
    assert 'rough: seat peak' in out and 'head' in out and 'a_w' in out


@pytest.mark.parametrize('argv, message', [
    (['--column', 'bumpy', '--rate', '100'], "no column 'bumpy'"),
    (['--column', 'rough', '--rate', '1e6'], 'sample rate must be'),
    (['--column', 'rough', '--rate', '2'], 'must cover'),
])
def test_bad_input_is_one_line(csv_file, capsys, argv, message):
    path, _ = csv_file
    code, out, err = run_predict(['--csv', str(path), *argv], capsys)
    assert code == 2 and out == '' and message in err and err.count('\n') == 1
