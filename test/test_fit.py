"""seat-occupant fit and the shipped iso5982_fit preset: against ISO 5982's own formula, against
targets numpy writes from the time-domain sweep (independent of the linear solver the fit
uses), and against targets no preset can reach."""

import json
import re
import shlex

import numpy as np
import pytest
import yaml

from seat_occupant_sim.cli import main
from seat_occupant_sim.model import MODEL_OPTIONS, load_preset, model_from_options, run_sweep
from seat_occupant_sim.model.experiment import without_forces
from seat_occupant_sim.model.fit import parse_free, scaled
from seat_occupant_sim.model.iso5982 import seat_to_head
from seat_occupant_sim.model.linear import linearised_response
from seat_occupant_sim.model.presets import preset_path, read_preset

HEAD = 0
KNOWN = {'k.cervical_spine': 1.6, 'c.cervical_spine': 0.5, 'k.thoracolumbar_spine': 0.8,
         'c.thoracolumbar_spine': 1.3, 'k.viscera': 2.0, 'c.viscera': 0.7}


def test_shipped_preset_meets_iso5982_over_its_band():
    """5 % rms and 10 % at worst, on a grid of its own (linear in f, 2000 points) rather than
    the fit's log-spaced one."""
    f = np.linspace(0.5, 20.0, 2000)
    h = linearised_response(load_preset('iso5982_fit'), f)[:, HEAD]
    error = np.abs(h) / np.abs(seat_to_head(f)) - 1.0
    assert np.sqrt(np.mean(error ** 2)) < 0.05
    assert np.abs(error).max() < 0.10
    paper = np.abs(linearised_response(load_preset('muksian_nash_1974'), f)[:, HEAD])
    assert np.abs(paper / np.abs(seat_to_head(f)) - 1).max() > 0.2     # what the fit changed


def test_shipped_preset_records_a_residual_it_has_and_the_command_that_made_it(tmp_path):
    raw = read_preset('iso5982_fit')
    record = raw['fit']
    assert record['band_hz'] == [0.5, 20.0] and record['start_preset'] == 'muksian_nash_1974'
    words = shlex.split(record['command'])
    assert words[:2] == ['seat-occupant', 'fit']
    out = tmp_path / 'again.yaml'
    words[words.index('--out') + 1] = str(out)
    assert main(words[1:]) == 0
    again = yaml.safe_load(out.read_text())
    # reproducible: to the fit's tolerance, since machines whose BLAS round differently move
    # the optimum in the last of the file's 7 significant digits
    assert again['elements'].keys() == raw['elements'].keys()
    for element, values in raw['elements'].items():
        assert again['elements'][element] == pytest.approx(values, rel=1e-5), element
    assert again['fit']['residual'] == pytest.approx(record['residual'], abs=1e-5)
    f = np.union1d(np.geomspace(0.5, 20.0, 200), record['nonlinear_check']['frequencies_hz'])
    h = linearised_response(load_preset('iso5982_fit'), f)[:, HEAD]
    error = np.abs(h) / np.abs(seat_to_head(f)) - 1.0
    assert record['residual']['modulus_rms'] == pytest.approx(np.sqrt(np.mean(error ** 2)),
                                                              abs=1e-6)
    assert record['residual']['modulus_max'] == pytest.approx(np.abs(error).max(), abs=1e-6)
    assert record['nonlinear_check']['modulus_max'] < 0.10


def test_every_entry_point_takes_the_fitted_preset(tmp_path):
    choices = next(o for o in MODEL_OPTIONS if o.name == 'model.preset').choices
    assert 'iso5982_fit' in choices                                      # the node's parameter
    params, _ = model_from_options({'model.preset': 'iso5982_fit'})
    assert params.name == 'iso5982_fit'
    assert main(['sweep', '--preset', 'iso5982_fit', '--freqs', '5', '--no-heart',
                 '--csv', str(tmp_path / 's.csv')]) == 0
    assert main(['response', '--linearised', '--preset', 'iso5982_fit', '--freqs', '5',
                 '--csv', str(tmp_path / 'r.csv')]) == 0
    assert preset_path('iso5982_fit').parent.name == 'presets'


def sweep_target(tmp_path, known: dict) -> tuple:
    """The known preset's head transmissibility from the time-domain sweep, saved by numpy."""
    start = load_preset('muksian_nash_1974_linear')
    free = parse_free('cervical_spine,thoracolumbar_spine,viscera')
    truth = scaled(start, free, [known[f.name] for f in free])
    f = np.geomspace(0.5, 20.0, 25)
    _, integration = model_from_options({'model.preset': 'muksian_nash_1974_linear'})
    sweep = run_sweep(without_forces(truth), integration, f, g=0.1, ratio='fundamental',
                      workers=2)
    path = tmp_path / 'lab.csv'
    np.savetxt(path, np.column_stack((f, sweep.fundamental[:, HEAD], sweep.phase_deg[:, HEAD])),
               delimiter=',', header='freq_hz,gain,phase_deg', comments='')
    return path, truth, f


def test_fit_to_a_known_preset_recovers_its_curve_and_its_factors(tmp_path, capsys):
    path, truth, f = sweep_target(tmp_path, KNOWN)
    out = tmp_path / 'recovered.yaml'
    assert main(['fit', '--csv', str(path), '--columns', 'freq_hz,gain,phase_deg',
                 '--preset', 'muksian_nash_1974_linear', '--out', str(out), '--json',
                 '--no-check']) == 0
    record = json.loads(capsys.readouterr().out)
    recovered = load_preset(str(out))
    fine = np.geomspace(0.5, 20.0, 400)
    ours = np.abs(linearised_response(recovered, fine)[:, HEAD])
    theirs = np.abs(linearised_response(truth, fine)[:, HEAD])
    assert np.abs(ours / theirs - 1).max() < 0.01                       # the curve
    assert record['residual']['modulus_max'] < 1e-3                     # sweep vs linear: 1e-7
    assert record['unidentifiable'] == [] and record['at_bound'] == []
    for name, value in KNOWN.items():                                   # and the parameters
        assert record['factors'][name] == pytest.approx(value, rel=0.01), name


def test_a_factor_without_effect_is_named_and_left_alone(capsys, tmp_path):
    """With friction stuck, torso and back move as one: the costovertebral element is idle."""
    out = tmp_path / 'idle.yaml'
    assert main(['fit', '--preset', 'muksian_nash_1974', '--free', 'costovertebral,k.viscera',
                 '--no-check', '--out', str(out), '--json']) == 0
    record = json.loads(capsys.readouterr().out)
    assert record['unidentifiable'] == ['k.costovertebral', 'c.costovertebral']
    assert record['factors']['k.costovertebral'] == 1.0
    assert read_preset(str(out))['elements']['costovertebral'] == \
        read_preset('muksian_nash_1974')['elements']['costovertebral']


def test_a_target_out_of_reach_ends_with_its_residual_stated(tmp_path, capsys):
    path = tmp_path / 'flat.csv'
    f = np.geomspace(1.0, 10.0, 30)
    np.savetxt(path, np.column_stack((f, np.full(f.size, 3.0))), delimiter=',',
               header='f,modulus', comments='')
    out = tmp_path / 'flat.yaml'
    assert main(['fit', '--csv', str(path), '--columns', 'f,modulus', '--out', str(out),
                 '--json', '--amplitude', '0.5']) == 0
    captured = capsys.readouterr()
    record = json.loads(captured.out)
    assert record['residual']['modulus_rms'] > 0.3                      # |H| 3 is out of reach
    assert record['residual']['phase_rms_deg'] is None
    assert f'{100 * record["residual"]["modulus_rms"]:.2f} % rms' in captured.err
    assert record['at_bound']                                           # pushed to its bounds
    assert read_preset(str(out))['fit']['residual'] == record['residual']
    assert record['nonlinear_check']['amplitude_m_s2_rms'] == 0.5


@pytest.mark.parametrize('argv, message', [
    (['--csv', 'x.csv'], '--csv needs --columns'),
    (['--columns', 'f,m'], '--columns goes with --csv'),
    (['--free', 'spine,cervical_spine'], 'both scale'),
    (['--free', 'k.neck'], 'not [k.|c.]GROUP'),
    (['--amplitude', '0'], '--amplitude'),
])
def test_bad_requests_are_refused_with_the_reason(argv, message, tmp_path, capsys):
    assert main(['fit', *argv, '--out', str(tmp_path / 'x.yaml')]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / 'x.yaml').exists()


def test_a_csv_without_the_named_column_is_refused(tmp_path, capsys):
    path = tmp_path / 'lab.csv'
    path.write_text('f,gain\n1,1.0\n2,1.1\n')
    assert main(['fit', '--csv', str(path), '--columns', 'f,modulus',
                 '--out', str(tmp_path / 'x.yaml')]) == 2
    assert "no column 'modulus'" in capsys.readouterr().err


def test_the_node_runs_the_fitted_preset(tmp_path, probe):
    from helpers.node_process import NodeProcess
    from seat_occupant_msgs.msg import OccupantState
    states = probe.listen(OccupantState, 'occupant/state')
    with NodeProcess(tmp_path, model__preset='iso5982_fit') as node:
        probe.wait_for(lambda: len(states) > 5, 60, 'states from the node')
        assert node.alive(), node.output()
    assert 'occupant model iso5982_fit' in node.output()


def test_a_preset_record_must_be_a_mapping_and_other_keys_stay_refused(tmp_path):
    from seat_occupant_sim.model import ParameterError
    text = preset_path('muksian_nash_1974').read_text()
    for extra, message in (('fit: 3\n', 'fit: must be a mapping'),
                           ('fitted: {}\n', 'unknown key(s) fitted')):
        path = tmp_path / 'p.yaml'
        path.write_text(text + extra)
        with pytest.raises(ParameterError, match=re.escape(message)):
            load_preset(str(path))


def test_a_check_the_sweep_cannot_run_is_refused_with_the_reason(tmp_path, capsys):
    path = tmp_path / 'slow.csv'
    f = np.array([0.05, 0.08, 0.1])
    np.savetxt(path, np.column_stack((f, np.ones(3))), delimiter=',', header='f,m', comments='')
    assert main(['fit', '--csv', str(path), '--columns', 'f,m', '--free', 'k.viscera',
                 '--out', str(tmp_path / 'x.yaml')]) == 2
    assert 'the nonlinear check' in capsys.readouterr().err
