"""Contract: the package meets python-control: the plant's transfer function, the
backlash's describing function equal to python-control's friction_backlash_nonlinearity
(whose argument is the whole gap, b = 2h), and the limit cycle python-control's
describing_function_response predicts equal to ours."""

import warnings

import control as ct
import numpy as np
import pytest

import hydroservo as hs


def test_to_control_is_the_element():
    third = hs.Plant.from_air(0.02)
    H = third.to_control()
    s = 1j * 700.0
    expected = third.K / (s * (third.T**2 * s**2 + 2 * third.zeta * third.T * s + 1))
    assert abs(H(s) - expected) <= 1e-12 * abs(expected)
    assert np.allclose(ct.poles(H), np.roots([third.T**2, 2 * third.zeta * third.T, 1, 0]))
    second = hs.Plant(4000.0, 1e-3).to_control()
    assert np.allclose(second.den[0][0], [1e-3, 1.0, 0.0]) and np.allclose(second.num[0][0], [4000.0])


@pytest.mark.parametrize("h", [1e-6, 20e-6, 0.5])
def test_our_describing_function_is_python_controls(h):
    ours = hs.Backlash(h)
    theirs = ct.friction_backlash_nonlinearity(2 * h)
    amplitudes = h * np.concatenate([[0.0, 0.5, 1.0], 1.0 + np.geomspace(1e-6, 1e4, 200)])
    a = ct.describing_function(ours, amplitudes)
    b = ct.describing_function(theirs, amplitudes)
    assert np.max(np.abs(a - b)) <= 1e-14
    # Through python-control's numerical harmonic (its own quadrature of our __call__):
    # the callable is the same backlash, within the quadrature's error at 2,000 points.
    c = ct.describing_function(hs.Backlash(h), amplitudes[4:], try_method=False, num_points=2000)
    assert np.max(np.abs(c - b[4:])) < 5e-3


@pytest.mark.parametrize(
    "plant",
    # (Not K·T = 8 or 20.14, whose cycles are at A/h = 1.019 and 1.0027: python-control's
    # refinement steps below A = h, where N = 0, and ends at A/h = 0.26 and 0.30.)
    [hs.Plant(4.0, 1.0), hs.Plant(1.4, 1.0, 0.2), hs.Plant.from_air(0.02)],
    ids=["second K·T=4 (two solutions)", "third by hand", "third v=2%"],
)
def test_python_controls_limit_cycle_is_ours(plant):
    h = 1.0  # python-control's refinement (scipy's BFGS) works in the units it is given
    amplitudes = np.linspace(1.0005, 40.0, 400) * h
    omega = np.geomspace(1e-3, 1e2, 1500) / plant.T
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a refinement that failed would warn
        response = ct.describing_function_response(plant.to_control(), hs.Backlash(h), amplitudes, omega=omega)
    # python-control lists a crossing once per grid cell it falls in, and a refinement
    # that starts near A = h can run below it (where N = 0): its distinct points above h.
    theirs = []
    for a, w in sorted((float(a) / h, float(w) * plant.T) for a, w in response.intersections):
        if a > 1.0 and not (theirs and abs(a - theirs[-1][0]) < 1e-4 * a):
            theirs.append((a, w))
    ours = [(p.amplitude_ratio, p.omega_tau) for p in hs.predict(plant)]
    assert len(theirs) == len(ours) >= 1
    H = plant.to_control()
    for (a, w), (pa, pw) in zip(ours, theirs):
        # Ours solves harmonic balance 1 + H(jω)N(A) = 0 to round-off, by python-control's
        # own H and N ...
        residual = abs(1 + H(1j * w / plant.T) * ct.describing_function(hs.Backlash(h), a * h))
        assert residual < 1e-9
        # ... and python-control's refined point is there within its optimiser's
        # tolerance (BFGS stops at a gradient of 1e-5 of |1 + HN|²).
        assert abs(pa - a) <= 2e-3 * a and abs(pw - w) <= 2e-3 * w


def test_backlash_runs_the_play():
    b = hs.Backlash(1.0)
    assert [b(x) for x in (0.5, 2.0, 1.5, 0.0, -2.0)] == [0.0, 1.0, 1.0, 1.0, -1.0]
    with pytest.raises(ValueError, match="h = 0"):
        hs.Backlash(0.0)
