"""A seat under the pelvis (input.mounting floor, seat.preset): the same model as before on a
rigid seat, the linearisation as the independent reference at small amplitude, the seats'
transmissibility and SEAT value, and the end stops of a suspension seat on a pothole."""

import argparse
import math

import numpy as np
import pytest

from seat_occupant_sim.cli.inputs import load_model
from seat_occupant_sim.comfort.metrics import evaluate
from seat_occupant_sim.model import ParameterError, Simulator, model_from_options
from seat_occupant_sim.model.linear import floor_response
from seat_occupant_sim.model.params import IntegrationParams
from seat_occupant_sim.model.seats import load_seat, seat_names
from seat_occupant_sim.seat_motion.random_ride import RandomRide

FLOOR = {'input.mounting': 'floor'}
QUIET = {'model.heartbeat.enabled': False, 'model.diaphragm.enabled': False}


def _floor(seat: str, **more) -> tuple:
    return model_from_options({**FLOOR, 'seat.preset': seat, **more})


def _run(sim: Simulator, floor_acc) -> tuple[np.ndarray, np.ndarray]:
    """Body and (pelvis, frame) absolute accelerations at each step end for the floor
    acceleration on the half-step grid."""
    body = sim.advance(floor_acc).copy()
    return body, sim.last_seat_accelerations.copy()


def _half_step_grid(duration_s: float, dt: float) -> np.ndarray:
    return np.arange(2 * round(duration_s / dt) + 1) * dt / 2


def test_presets_listed_and_rigid_is_no_seat():
    assert {'rigid', 'car_cushion', 'suspension_seat'} <= set(seat_names())
    assert load_seat('rigid') is None
    assert load_seat('suspension_seat').suspended and not load_seat('car_cushion').suspended


def test_floor_on_a_rigid_seat_is_the_seat_mounting_bit_for_bit():
    seat_params = model_from_options({})
    floor_params = _floor('rigid')
    assert floor_params == seat_params
    args = argparse.Namespace(config=None, preset=None, mounting='floor', seat='rigid')
    assert load_model(args) == seat_params
    t = _half_step_grid(1.0, seat_params[1].dt)
    drive = 2.0 * np.sin(2 * np.pi * 4.5 * t)
    a = Simulator(*seat_params).advance(drive).copy()
    b = Simulator(*floor_params).advance(drive).copy()
    assert np.array_equal(a, b)


def test_the_cli_options_reach_the_model():
    args = argparse.Namespace(config=None, preset=None, mounting='floor', seat='car_cushion')
    params, _ = load_model(args)
    assert params.seat == load_seat('car_cushion')


def test_a_seat_needs_the_floor_mounting_and_bad_values_are_refused(tmp_path):
    with pytest.raises(ParameterError, match='seat.preset: car_cushion needs input.mounting'):
        model_from_options({'seat.preset': 'car_cushion'})
    with pytest.raises(ParameterError, match='input.mounting: must be one of seat, floor'):
        model_from_options({'input.mounting': 'ceiling'})
    bad = tmp_path / 'soft.yaml'
    bad.write_text('name: soft\ndescription: x\npelvis_mass_kg: 18.5\n'
                   'cushion: {k1: -5.0, k3: 0.0, c1: 100.0, c3: 0.0}\nsuspension: null\n')
    with pytest.raises(ParameterError, match=r'soft.yaml: seat.cushion.k1: must be within'):
        _floor(str(bad))


def test_car_cushion_resonates_where_its_source_says():
    """Car seats with a person on them resonate near 4 Hz (Wei & Griffin 1998; the preset's
    comment): the linearised floor-to-seat transmissibility with the occupant peaks there
    within 10 %."""
    params, _ = _floor('car_cushion')
    f = np.linspace(1.0, 20.0, 1901)
    seat = np.abs(floor_response(params, f)[:, 6])
    assert f[seat.argmax()] == pytest.approx(4.0, rel=0.10)
    assert 1.5 < seat.max() < 3.0


@pytest.mark.parametrize('seat', ['car_cushion', 'suspension_seat'])
def test_small_amplitude_is_the_linearisation(seat):
    """At 0.05 m/s² the cubic terms and the end stops are idle: the nonlinear model's steady
    state equals floor_response (exact for the linear occupant). Measured: 1.2e-5 to 2.5e-5
    of the largest ratio (what is left of the start's transient after 12 s); held to 1e-4."""
    params, integration = _floor(seat, **{'model.preset': 'muksian_nash_1974_linear', **QUIET})
    dt = integration.dt
    for f0 in (1.5, 4.0, 9.0):
        t = _half_step_grid(12.0, dt)
        body, seat_acc = _run(Simulator(params, integration), 0.05 * np.sin(2 * np.pi * f0 * t))
        ends = t[2::2]
        last = ends >= ends[-1] - 4.0 / f0 * math.ceil(f0)   # whole periods at the end
        phasor = np.exp(-2j * np.pi * f0 * ends[last])
        measured = [2 * np.mean(x[last] * phasor) / (-1j * 0.05)
                    for x in (body[:, 0], body[:, 2], seat_acc[:, 0], seat_acc[:, 1])]
        expected = floor_response(params, [f0])[0][[0, 2, 6, 7]]
        np.testing.assert_allclose(measured, expected, rtol=1e-4, atol=1e-6)


def test_the_reference_and_the_kernel_agree_with_a_seat():
    params, _ = _floor('suspension_seat')
    integration = IntegrationParams('rk4', 1e-4)
    t = _half_step_grid(0.3, 1e-4)
    drive = 30.0 * np.sin(2 * np.pi * 3.0 * t)      # drives the end stops too
    compiled = Simulator(params, integration)
    reference = Simulator(params, integration, backend='python')
    a, sa = _run(compiled, drive)
    b, sb = _run(reference, drive)
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(sa, sb, rtol=1e-10, atol=1e-10)


def _seat_value(seat: str) -> float:
    """SEAT (ISO 10326-1) on a 2-20 Hz random floor: a_w (Wk) of the seat surface over the
    floor's, from 60 s after 5 s of settling."""
    params, integration = _floor(seat)
    dt = integration.dt
    t = _half_step_grid(65.0, dt)
    floor = RandomRide(1.0, 2.0, 20.0, seed=3).acceleration(t)
    _, seat_acc = _run(Simulator(params, integration), floor)
    fs = 1.0 / dt
    floor_aw = evaluate(floor[2::2], fs, 'Wk', settle_s=5.0).a_w
    seat_aw = evaluate(seat_acc[:, 0], fs, 'Wk', settle_s=5.0).a_w
    return seat_aw / floor_aw


def test_suspension_seat_attenuates_a_random_floor_more_than_the_cushion():
    """Measured: SEAT 28 % for suspension_seat, 87 % for car_cushion (its 4 Hz resonance
    amplifies where Wk weighs most; above 6 Hz it isolates)."""
    suspension = _seat_value('suspension_seat')
    cushion = _seat_value('car_cushion')
    assert suspension < 1.0
    assert cushion > suspension


def test_a_pothole_drives_the_end_stops_without_losing_the_model():
    """A 3 g half-sine of 0.1 s at the floor: the frame runs onto its stops, the model stays
    finite and the travel beyond the free travel stays bounded (the buffers' stiffness)."""
    params, integration = _floor('suspension_seat')
    dt = integration.dt
    t = _half_step_grid(3.0, dt)
    pothole = np.where((t > 0.5) & (t < 0.6), 3 * 9.80665 * np.sin(np.pi * (t - 0.5) / 0.1),
                       0.0)
    sim = Simulator(params, integration)
    body, seat_acc = _run(sim, pothole)
    frame = sim.last_seat_displacements[:, 1]
    assert sim.is_finite() and np.isfinite(body).all() and np.isfinite(seat_acc).all()
    assert sim.end_stop_contacts >= 1
    travel = params.seat.free_travel
    assert np.abs(frame).max() > travel
    assert np.abs(frame).max() < travel + 0.03     # measured: 9 mm into the stops, one contact


def test_the_sweep_on_a_seat_is_its_linearisation_at_small_amplitude():
    """`sweep --seat`: at 0.02 g the cubic terms are idle, so the nonlinear sweep's
    fundamental ratios (time integration to steady state) equal the frequency-domain
    linearisation: the seat surface over the floor (the seat's transmissibility), the bodies
    over the floor and over the seat surface. Measured: within 2.5e-6 relative; held to 1e-4."""
    from seat_occupant_sim.model import run_sweep
    params, integration = _floor('car_cushion', **{'model.preset': 'muksian_nash_1974_linear',
                                                   **QUIET})
    freqs = [2.0, 4.0, 9.0]
    result = run_sweep(params, integration, freqs, g=0.02, ratio='fundamental')
    linear = np.abs(floor_response(params, freqs))
    np.testing.assert_allclose(result.floor_ratios, linear[:, [6, 0, 1, 2, 3, 4, 5]], rtol=1e-4)
    np.testing.assert_allclose(result.ratios, linear[:, :6] / linear[:, 6:7], rtol=1e-4)
    assert result.floor_ratios[1, 0] > 1.5 > result.floor_ratios[2, 0]   # 4 Hz resonance


def test_the_sweep_command_takes_a_seat_and_adds_the_floor_columns(tmp_path):
    from seat_occupant_sim.cli import main as cli
    out = tmp_path / 'sweep.csv'
    assert cli(['sweep', '--seat', 'suspension_seat', '--freqs', '1.5,8', '--no-heart',
                '--csv', str(out)]) == 0
    header, *rows = out.read_text().splitlines()
    names = header.split(',')
    assert names[7:] == ['seat_over_floor'] + [f'{b}_over_floor' for b in
                                               ('head', 'back', 'torso', 'thorax', 'diaphragm',
                                                'abdomen')]
    table = np.array([[float(v) for v in row.split(',')] for row in rows])
    seat = table[:, names.index('seat_over_floor')]
    assert seat[0] > 1.0 > seat[1]      # the suspension resonates at 1.5 Hz, isolates at 8 Hz
