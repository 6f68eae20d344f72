"""Contract: the package's results are the command line's --json, key for key and bit
for bit (both are made by the same code, and a float crosses to Python exactly)."""

import math

import numpy as np
import pytest

import hydroservo as hs
from conftest import cli, cli_json


@pytest.mark.parametrize("v, h", [(0.02, 20e-6), (0.035, 7e-6), (0.016, 40e-6)])
def test_critical_equals_the_cli(v, h):
    ours = hs.critical(hs.Plant.from_air(v), h)
    theirs = cli_json("critical", "--v", repr(v), "--h", repr(h), "--json")
    assert ours.to_dict() == theirs
    assert ours.x0_critical == theirs["x0_critical"]
    assert ours.amplitude_critical == theirs["amplitude_critical"]


def test_critical_from_above_and_by_hand_equals_the_cli():
    plant = hs.Plant(1000.0, 6e-4, 0.25)
    ours = hs.critical(plant, 15e-6, start="above", tol=1e-10)
    theirs = cli_json(
        "critical", "--k", "1000", "--t", "6e-4", "--two-zeta", "0.5", "--h", "15e-6",
        "--initial", "above", "--tol", "1e-10", "--json",
    )
    assert ours.to_dict() == theirs


def test_plant_from_air_equals_params():
    for v in (0.0, 0.01, 0.02, 0.1):
        plant = hs.Plant.from_air(v)
        assert plant.to_dict() == cli_json("params", "--v", repr(v), "--json")
        assert (plant.order, plant.K, plant.T, plant.zeta) == (3, plant.to_dict()["K"], plant.to_dict()["T"], plant.to_dict()["zeta"])
    heavy = hs.Plant.from_air(0.02, mass=2.0, p0=5e6)
    assert heavy.to_dict() == cli_json("params", "--v", "0.02", "--mass", "2", "--p0", "5e6", "--json")


@pytest.mark.parametrize("k, t, h", [(4000.0, 1e-3, 10e-6), (20000.0, 1e-3, 3e-6), (2000.0, 1e-3, 10e-6)])
def test_limit_cycle_equals_the_cli(k, t, h):
    ours = hs.limit_cycle(hs.Plant(k, t), h)
    theirs = cli_json("limit-cycle", "--order", "2", "--k", repr(k), "--t", repr(t), "--h", repr(h), "--json")
    assert ours.to_dict() == theirs


@pytest.mark.parametrize("command", [None, "step:1e-4", "sine:5e-5:40"])
def test_simulate_equals_the_cli(command):
    plant = hs.Plant.from_air(0.02)
    args = ["simulate", "--v", "0.02", "--h", "2e-5", "--x0", "1.2e-4", "--t-end", "0.02", "--sample", "2.5e-4", "--format", "json"]
    if command:
        args += ["--command", command]
    theirs = cli_json(*args)
    run = hs.simulate(plant, 2e-5, 1.2e-4, 0.02, 2.5e-4, command=command)
    samples = theirs["samples"]
    assert len(run) == len(samples)
    for ours, key in ((run.t, "t"), (run.x, "x"), (run.y, "v"), (run.z, "a"), (run.xk, "xk")):
        assert ours.dtype == np.float64
        assert ours.tolist() == [s[key] for s in samples], key
    assert run.mode == [s["mode"] for s in samples]
    if command:
        assert run.xa.tolist() == [s["xa"] for s in samples]
    else:
        assert not run.xa.any()
    events = [e.to_dict() for e in run.events]
    if not command:  # the CLI writes x_a beside the events of a commanded run only
        events = [{k: v for k, v in e.items() if k != "xa"} for e in events]
    assert events == theirs["events"]
    assert (run.stop, run.events_total, run.diverged) == (theirs["stop"], theirs["events_total"], theirs["diverged"])


def test_simulate_rk4_equals_the_cli():
    run = hs.simulate(hs.Plant(4000.0, 1e-3), 1e-5, 5e-5, 0.05, 1e-3, method="rk4", dt=5e-5)
    theirs = cli_json(
        "simulate", "--order", "2", "--k", "4000", "--t", "1e-3", "--h", "1e-5", "--x0", "5e-5",
        "--t-end", "0.05", "--sample", "1e-3", "--method", "rk4", "--dt", "5e-5", "--format", "json",
    )
    assert run.x.tolist() == [s["x"] for s in theirs["samples"]]


def test_bode_equals_the_cli():
    theirs = cli_json("bode", "--v", "0.012", "--h", "5e-6", "--amplitude", "1e-4", "--from", "5", "--to", "200", "--points", "4", "--json")
    freqs = [r["f"] for r in theirs]
    ours = hs.bode(hs.Plant.from_air(0.012), 5e-6, 1e-4, freqs)
    assert [r.to_dict() for r in ours.rows] == theirs
    gains = [np.nan if r["gain"] is None else r["gain"] for r in theirs]
    np.testing.assert_array_equal(ours.gain, gains)
    assert ours.to_pandas().shape[0] == 4


def test_fit_equals_the_cli(tmp_path):
    run = hs.simulate(hs.Plant.from_air(0.02), 20e-6, 100e-6, 0.015, 1e-4)
    rng = np.random.default_rng(7)
    x = run.x + rng.normal(0.0, 2e-7, len(run))
    path = tmp_path / "record.csv"
    path.write_text("t_s,x_m\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(run.t.tolist(), x.tolist())))
    ours = hs.fit(run.t, x)
    assert ours.to_dict() == cli_json("fit", "--data", str(path), "--json")
    assert abs(ours.h - 20e-6) < 4 * ours.std.h
    profiled = hs.fit(run.t, x, profile=True, name=str(path))
    assert profiled.to_dict() == cli_json("fit", "--data", str(path), "--profile", "--json")
    h = profiled.profile.h
    assert h.lo95 < h.lo68 < profiled.h < h.hi68 < h.hi95


def test_tables_equal_reproduce():
    assert [t.to_dict() for t in hs.tables()] == cli_json("reproduce", "--json")
    assert [t.to_dict() for t in hs.tables("table1")] == cli_json("reproduce", "--values", "table1", "--json")
    assert hs.tables()[0].rows[0]["values"][0].paper > 0
