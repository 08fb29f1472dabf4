"""SeatIntegrator: drift control of a biased input, exactness, streaming."""

import math

import numpy as np
import pytest

from seat_occupant_sim.seat_motion import SeatIntegrator, Sinusoid

DT = 1e-4


def grid(duration_s):
    """Half-step grid times 0, dt/2, ..., duration_s."""
    return 0.5 * DT * np.arange(int(round(2 * duration_s / DT)) + 1)


def run_in_ticks(integrator, acc, substeps):
    """Feed acc tick by tick (2n+1 points sharing endpoints) and join the outputs."""
    velocity, displacement = [np.array([0.0])], [np.array([0.0])]
    for start in range(0, acc.size - 1, 2 * substeps):
        v, d = integrator.update(acc[start:start + 2 * substeps + 1])
        velocity.append(v[1:])
        displacement.append(d[1:])
    return np.concatenate(velocity), np.concatenate(displacement)


def steady_displacement(t, amplitude, f_hz, corner_hz):
    """Expected steady displacement for amplitude*sin(2 pi f t): H(jw)/(jw)^2 applied."""
    w, wc = 2 * math.pi * f_hz, 2 * math.pi * corner_hz
    s = 1j * w
    gain = s**3 / (s**3 + 2 * wc * s**2 + 2 * wc**2 * s + wc**3) / s**2
    return amplitude * np.abs(gain) * np.sin(w * t + np.angle(gain))


@pytest.mark.parametrize('f_hz', [1.0, 5.0])
def test_biased_accelerometer_does_not_make_the_displacement_run_away(f_hz):
    t = grid(60.0)
    bias, amplitude = 0.2, 3.0
    acc = bias + amplitude * np.sin(2 * math.pi * f_hz * t)
    velocity, displacement = SeatIntegrator(DT, corner_hz=0.1).update(acc)
    late = t > 45.0
    expected = steady_displacement(t[late], amplitude, f_hz, 0.1)
    scale = np.max(np.abs(expected))
    assert np.max(np.abs(displacement[late] - expected)) < 1e-3 * scale
    assert np.max(np.abs(displacement)) < 0.5 + scale            # bounded all along
    np.testing.assert_allclose(np.gradient(displacement, 0.5 * DT)[late], velocity[late],
                               atol=1e-4 * np.max(np.abs(velocity)))
    _, plain = SeatIntegrator(DT, corner_hz=0.0).update(acc)       # what it prevents:
    runaway = 0.5 * bias * 60.0**2 + amplitude / (2 * math.pi * f_hz) * 60.0
    assert plain[-1] == pytest.approx(runaway, rel=1e-3)


def test_the_corner_sets_the_passband():
    t = grid(80.0)
    acc = np.sin(2 * math.pi * 20.0 * t)
    _, displacement = SeatIntegrator(DT, corner_hz=2.0).update(acc)
    late = t > 70.0
    expected = steady_displacement(t[late], 1.0, 20.0, 2.0)
    np.testing.assert_allclose(displacement[late], expected,
                               atol=1e-4 * np.max(np.abs(expected)))


def test_streaming_by_ticks_equals_one_call():
    t = grid(3.0)
    acc = np.random.default_rng(5).normal(0.0, 1.0, t.size)
    whole = SeatIntegrator(DT).update(acc)
    ticked = run_in_ticks(SeatIntegrator(DT), acc, substeps=50)
    for a, b in zip(whole, ticked):
        np.testing.assert_allclose(b, a, rtol=1e-10, atol=1e-14)
    integrator = SeatIntegrator(DT)
    integrator.update(acc)
    assert integrator.velocity == pytest.approx(whole[0][-1])
    assert integrator.displacement == pytest.approx(whole[1][-1])
    integrator.reset()
    assert integrator.velocity == 0.0 and integrator.displacement == 0.0


def test_without_drift_control_it_is_the_exact_double_integral():
    source = Sinusoid(7.0, 0.5)
    t = grid(2.0)
    velocity, displacement = SeatIntegrator(DT, corner_hz=0.0).update(source.acceleration(t))
    d, v, _ = source.kinematics(t)                 # exact, starting from v(0), d(0)
    # the input is taken piecewise linear: trapezoid error h^2/12 * |a'| per unit time
    h, a_max, w = 0.5 * DT, 0.5 * 9.80665, 2 * math.pi * 7.0
    np.testing.assert_allclose(velocity, v - v[0], rtol=0, atol=1.001 * h**2 * a_max * w / 6)
    np.testing.assert_allclose(displacement, d - d[0] - v[0] * t, rtol=0,
                               atol=h**2 * a_max * (2 + w * t[-1]) / 6)


def test_refuses_bad_arguments():
    with pytest.raises(ValueError, match='corner_hz'):
        SeatIntegrator(DT, corner_hz=-1.0)
    with pytest.raises(ValueError, match='dt'):
        SeatIntegrator(0.0)
    with pytest.raises(ValueError, match='1-d'):
        SeatIntegrator(DT).update(np.zeros((2, 3)))


def test_the_compiled_modes_give_lfilters_samples():
    """The recursion that replaced scipy.signal.lfilter, on the integrator's own modes."""
    from scipy.signal import lfilter
    integrator = SeatIntegrator(DT)
    u = Sinusoid(5.0, 1.0).kinematics(grid(0.2))[2] + 0.3
    velocity, displacement = integrator.update(u)
    modes = []
    for b0, b1, pole_step in integrator._filters:
        modes.append(lfilter([b0, b1], [1.0, -pole_step], u, zi=[-b0 * u[0]])[0])
    (v0, d0), (v1, d1) = integrator._weights
    for ours, theirs in ((velocity, (v0 * modes[0] + v1 * modes[1]).real),
                         (displacement, (d0 * modes[0] + d1 * modes[1]).real)):
        assert np.allclose(ours, theirs, rtol=1e-12, atol=1e-12 * np.abs(theirs).max())
