"""Contract: a Run's arrays are float64 samples of the motion, to_pandas() holds them,
and the events are the reversals the samples show."""

import numpy as np

import hydroservo as hs


def test_run_arrays_and_frames():
    plant = hs.Plant(4000.0, 1e-3)
    run = hs.simulate(plant, 10e-6, 80e-6, 0.05, 1e-4)
    assert len(run) == 501 and run.t[-1] == 0.05
    for a in (run.t, run.x, run.y, run.z, run.xk, run.xa):
        assert a.dtype == np.float64 and a.shape == (501,)
    frame = run.to_pandas()
    assert list(frame.columns) == ["t", "x", "y", "z", "xk", "xa", "mode"]
    assert (frame["x"].to_numpy() == run.x).all()
    # The backlash's output stays within h of the piston.
    assert np.all(np.abs(run.x - run.xk) <= 10e-6 * (1 + 1e-9))
    # The second-order loop at K·T = 4 settles onto its limit cycle: the late swing is
    # the cycle's amplitude.
    cycle = hs.limit_cycle(plant, 10e-6)
    late = run.x[run.t > 0.03]
    assert abs(late.max() - cycle.amplitude) < 0.02 * cycle.amplitude
    events = run.events_to_pandas()
    assert len(events) == len(run.events) > 5
    assert run.events[0].t > 0


def test_commanded_run_follows_its_command():
    run = hs.simulate(hs.Plant.from_air(0.01), 5e-6, 0.0, 0.05, 1e-4, command="step:1e-4")
    assert run.command == "step:0.0001"  # the spec as the app's links write it
    assert (run.xa == 1e-4).all()
    assert abs(run.x[-1] - 1e-4) <= 5e-6 * (1 + 1e-9)
