"""Contract: bad input is a ValueError with the engine's words, never a crash, a panic
or a NaN result."""

import math

import numpy as np
import pytest

import hydroservo as hs


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda: hs.Plant.from_air(1.5), "air volume ratio"),
        (lambda: hs.Plant.from_air(float("nan")), "air volume ratio"),
        (lambda: hs.Plant(-1.0, 1e-3), "K"),
        (lambda: hs.Plant(1000.0, 0.0), "T"),
        (lambda: hs.Plant(1000.0, 1e-3, order=3), "zeta"),
        (lambda: hs.Plant(1000.0, 1e-3, 0.2, order=2), "zeta"),
        (lambda: hs.Plant(1000.0, 1e-3, order=4), "order"),
        (lambda: hs.Plant.from_air(0.02, weight=3.0), "weight"),
        (lambda: hs.Plant.from_air(0.02, mass=-1.0), "mass"),
        (lambda: hs.critical(hs.Plant.from_air(0.02), -1e-6), "backlash h"),
        (lambda: hs.critical(hs.Plant.from_air(0.02), 2e-5, start="sideways"), "start"),
        (lambda: hs.critical(hs.Plant.from_air(0.02), 2e-5, method="euler"), "method"),
        (lambda: hs.limit_cycle(hs.Plant(4000.0, 1e-3), float("inf")), "backlash h"),
        (lambda: hs.simulate(hs.Plant(4000.0, 1e-3), 1e-5, 1e-4, 0.01, 1e-4, command="jump:3"), "command"),
        (lambda: hs.simulate(hs.Plant(4000.0, 1e-3), 1e-5, 1e-4, -1.0, 1e-4), "duration"),
        (lambda: hs.simulate(hs.Plant(4000.0, 1e-3), 1e-5, 1e-4, 1.0, 1e-9), "samples"),
        (lambda: hs.bode(hs.Plant.from_air(0.01), 1e-5, 0.0, [10.0]), "amplitude"),
        (lambda: hs.bode(hs.Plant.from_air(0.01), 1e-5, 1e-4, [-3.0]), "frequency"),
        (lambda: hs.fit([0.0, 1.0], [0.0, 1.0]), "samples"),
        (lambda: hs.fit(np.arange(50.0), np.full(50, np.nan)), "finite"),
        (lambda: hs.tables("table9"), "values"),
        (lambda: hs.describing_function(0.0, 1.0), "h = 0"),
        (lambda: hs.critical_many(["a"], [1e-5]), "expected numbers"),
        (lambda: hs.Plant(1.0, 1.0, order=300), "order = 300"),
        (lambda: hs.Plant.from_air(0.02, order=2.9), "order = 2.9"),
        (lambda: hs.critical_many([0.02], 2e-5, threads=-1), "threads = -1"),
        (lambda: hs.fit(np.arange(50.0) * 1e-4, np.zeros(50), starts=0), "starts = 0"),
        (lambda: hs.fit(np.arange(50.0) * 1e-4, np.zeros(50), order=2, mass=2.0), "physical data"),
    ],
)
def test_bad_input_is_a_value_error_with_words(call, words):
    with pytest.raises(ValueError, match=words):
        call()


def test_a_plant_is_not_a_number():
    with pytest.raises(TypeError, match="Plant"):
        hs.critical(0.02, 2e-5)


def test_a_diverging_run_says_so_and_stays_finite():
    # The third-order loop at v = 2 % from far above x0_c grows without bound.
    run = hs.simulate(hs.Plant.from_air(0.02), 20e-6, 5e-4, 2.0, 1e-4)
    assert run.diverged and "diverged" in run.stop
    assert np.isfinite(run.x).all() and np.isfinite(run.z).all()
    assert len(run) < 20001


def test_results_are_read_only_and_name_their_keys():
    r = hs.limit_cycle(hs.Plant(4000.0, 1e-3), 1e-5)
    with pytest.raises(AttributeError, match="amplitude"):
        r.amplitud
    with pytest.raises(AttributeError):
        r.amplitude = 1.0
    assert math.isclose(r.amplitude_ratio, r.amplitude / 1e-5, rel_tol=1e-15)


def test_results_and_tables_survive_pickle_and_copy():
    import copy
    import pickle

    r = hs.critical(hs.Plant.from_air(0.02), 20e-6)
    for other in (pickle.loads(pickle.dumps(r)), copy.copy(r), copy.deepcopy(r)):
        assert other.to_dict() == r.to_dict() and other.x0_critical == r.x0_critical
    t = hs.critical_many([0.02, 0.03], 20e-6)
    back = pickle.loads(pickle.dumps(t))
    np.testing.assert_array_equal(back.x0_critical, t.x0_critical)
    run = hs.simulate(hs.Plant(4000.0, 1e-3), 1e-5, 5e-5, 0.01, 1e-3)
    again = pickle.loads(pickle.dumps(run))
    assert again.x.tolist() == run.x.tolist() and again.events[0].t == run.events[0].t
