"""Contract: the FMU (target/fmu/hydroservo.fmu, scripts/build-fmu.sh) passes FMPy's
validation; under FMPy its release and its held step equal `hydroservo-cli simulate` at
the communication points within 1e-9 of the motion; a sine given at the communication
points departs from the CLI's continuous sine only by the input's hold over a step, by
an amount proportional to the step; bad parameters and inputs are FMI errors with the
core's words in the host's logger, not a crash."""

import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[3]
FMU = os.environ.get("HYDROSERVO_FMU") or str(ROOT / "target" / "fmu" / "hydroservo.fmu")
CLI = os.environ.get("HYDROSERVO_CLI") or str(ROOT / "target" / "debug" / "hydroservo-cli")


@pytest.fixture(scope="module", autouse=True)
def built():
    if not os.path.exists(FMU):
        pytest.fail(f"{FMU} is not built: run scripts/build-fmu.sh (scripts/test-python.sh does)")


def cli_samples(*args):
    out = subprocess.run([CLI, "simulate", *args, "--format", "json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)["samples"]


def run(start_values, stop, step, input=None, log=None):
    messages = [] if log is None else log

    def logger(env, name, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    return fmpy.simulate_fmu(
        FMU, start_values=start_values, stop_time=stop, output_interval=step,
        output=["x", "xdot", "xddot", "xk"], input=input, logger=logger,
    )


def motion_gap(result, samples):
    """max |FMU − CLI| over x, ẋ, ẍ, x_k, each relative to the largest |value| of the run."""
    # The CLI can leave out the sample at t_end itself, where k·Δτ rounds above the end
    # (v = 1.3 %: 120·Δτ·T2 = 0.030000000000000006 s); the FMU's host steps to the end.
    assert len(samples) <= len(result) <= len(samples) + 1
    result = result[: len(samples)]
    assert np.allclose(result["time"], [s["t"] for s in samples], rtol=0, atol=1e-12)
    gaps = {}
    for ours, key in (("x", "x"), ("xdot", "v"), ("xddot", "a"), ("xk", "xk")):
        theirs = np.array([s[key] for s in samples])
        gaps[ours] = np.max(np.abs(result[ours] - theirs)) / np.max(np.abs(theirs))
    return gaps


def test_fmpy_finds_no_problem():
    assert validate_fmu(FMU) == []


@pytest.mark.parametrize(
    "start, args",
    [
        ({"x0": 1.2e-4, "h": 2e-5}, ["--v", "0.02", "--h", "2e-5", "--x0", "1.2e-4"]),
        ({"x0": 8e-5, "h": 1e-5, "order": 2, "by_hand": True, "K": 4000.0, "T": 1e-3},
         ["--order", "2", "--k", "4000", "--t", "1e-3", "--h", "1e-5", "--x0", "8e-5"]),
        ({"x0": 6e-5, "h": 1.5e-5, "air_ratio": 0.013, "initial_backlash": 2},
         ["--v", "0.013", "--h", "1.5e-5", "--x0", "6e-5", "--xk0", "7.5e-5"]),
    ],
    ids=["third v=2%", "second by hand", "third from above"],
)
def test_a_release_equals_the_cli(start, args):
    result = run(start, 0.03, 2.5e-4)
    samples = cli_samples(*args, "--t-end", "0.03", "--sample", "2.5e-4")
    for name, gap in motion_gap(result, samples).items():
        assert gap <= 1e-9, (name, gap)


@pytest.mark.parametrize("amplitude", [1e-4, -3e-5])
def test_a_held_step_equals_the_cli(amplitude):
    held = np.array([(0.0, amplitude), (0.05, amplitude)], dtype=[("time", np.float64), ("xa", np.float64)])
    result = run({"h": 5e-6, "air_ratio": 0.01}, 0.05, 2e-4, input=held)
    samples = cli_samples("--v", "0.01", "--h", "5e-6", "--x0", "0", "--command", f"step:{amplitude!r}", "--t-end", "0.05", "--sample", "2e-4")
    for name, gap in motion_gap(result, samples).items():
        assert gap <= 1e-9, (name, gap)


def sine_gap(step):
    """The FMU fed a 40 Hz sine of 50 µm at its communication points against the CLI's
    continuous sine: max |Δx| over the run, in units of the amplitude."""
    a, f, stop = 5e-5, 40.0, 0.1
    t = np.arange(0.0, stop + step / 2, step)
    table = np.array(list(zip(t, a * np.sin(2 * math.pi * f * t))), dtype=[("time", np.float64), ("xa", np.float64)])
    result = run({"h": 5e-6, "air_ratio": 0.01}, stop, step, input=table)
    samples = cli_samples("--v", "0.01", "--h", "5e-6", "--x0", "0", "--command", f"sine:{a!r}:{f!r}", "--t-end", repr(stop), "--sample", repr(step))
    x = np.array([s["x"] for s in samples])
    return np.max(np.abs(result["x"] - x)) / a, a * 2 * math.pi * f * step / a


def test_a_sine_departs_by_the_hold_of_a_step():
    gap_coarse, bound_coarse = sine_gap(5e-4)
    gap_fine, bound_fine = sine_gap(2.5e-4)
    # The input held over a step lags the sine by half a step: the motion departs by at
    # most the input's change over a step (A·ω·Δt), and half as much at half the step.
    assert gap_coarse <= bound_coarse and gap_fine <= bound_fine, (gap_coarse, gap_fine)
    assert 1.5 <= gap_coarse / gap_fine <= 2.5, (gap_coarse, gap_fine)
    print(f"sine 50 µm at 40 Hz: max |Δx|/A = {gap_coarse:.4f} at Δt = 0.5 ms, {gap_fine:.4f} at 0.25 ms")


@pytest.mark.parametrize(
    "start, words",
    [
        ({"h": -1e-6}, "backlash h"),
        ({"air_ratio": 1.5}, "air volume ratio"),
        ({"order": 4}, "order"),
        ({"by_hand": True, "K": -5.0}, "K"),
        ({"initial_backlash": 7}, "initial_backlash"),
    ],
)
def test_a_bad_parameter_is_an_fmi_error_with_words(start, words):
    log = []
    with pytest.raises(Exception, match="fmi2ExitInitializationMode failed"):
        run(start, 0.01, 1e-3, log=log)
    errors = [m for status, _, m in log if status == 3]
    assert errors and words in errors[0], log


def test_a_non_finite_input_is_an_fmi_error_with_words():
    table = np.array([(0.0, 0.0), (0.004, np.nan), (0.01, np.nan)], dtype=[("time", np.float64), ("xa", np.float64)])
    log = []
    with pytest.raises(Exception, match="fmi2SetReal failed"):
        run({}, 0.01, 1e-3, input=table, log=log)
    assert any("finite" in m for _, _, m in log), log


def test_a_diverging_run_is_an_fmi_error_not_a_crash():
    # The third-order loop at v = 2 % released far above x0_c grows until the guard stops it.
    log = []
    with pytest.raises(Exception, match="fmi2DoStep failed"):
        run({"x0": 5e-4}, 5.0, 1e-3, log=log)
    assert any("diverged" in m for _, _, m in log), log


def test_the_c_interface_survives_null_pointers_and_wrong_calls(tmp_path):
    """FMI's C functions called as a careless host would: null instances and arrays, a
    wrong GUID or type, calls out of order, the unsupported functions; each an error
    status (3), never a crash, and the initial outputs readable in initialisation."""
    import ctypes
    import zipfile

    from fmpy import read_model_description

    with zipfile.ZipFile(FMU) as z:
        z.extractall(tmp_path)
    lib = ctypes.CDLL(str(tmp_path / "binaries" / "linux64" / "hydroservo.so"))
    guid = read_model_description(FMU).guid.encode()
    vp, uint_p, dbl_p = ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint), ctypes.POINTER(ctypes.c_double)
    lib.fmi2Instantiate.restype = vp
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, vp, ctypes.c_int, ctypes.c_int]
    for name in ("fmi2GetReal", "fmi2SetReal"):
        getattr(lib, name).argtypes = [vp, uint_p, ctypes.c_size_t, dbl_p]
    for name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2CancelStep"):
        getattr(lib, name).argtypes = [vp]
    lib.fmi2DoStep.argtypes = [vp, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    lib.fmi2FreeFMUstate.argtypes = [vp, vp]
    lib.fmi2GetFMUstate.argtypes = [vp, vp]
    lib.fmi2FreeInstance.argtypes = [vp]
    lib.fmi2GetVersion.restype = ctypes.c_char_p
    assert lib.fmi2GetVersion() == b"2.0"

    assert lib.fmi2Instantiate(b"s", 1, b"{another}", b"", None, 0, 0) is None
    assert lib.fmi2Instantiate(b"s", 0, guid, b"", None, 0, 0) is None  # Model Exchange
    c = lib.fmi2Instantiate(None, 1, guid, None, None, 0, 0)
    assert c is not None
    one = (ctypes.c_uint * 1)
    value = (ctypes.c_double * 1)()
    assert lib.fmi2GetReal(None, one(1), 1, value) == 3
    assert lib.fmi2GetReal(c, None, 1, value) == 3
    assert lib.fmi2DoStep(c, 0.0, 1e-3, 1) == 3  # not initialised
    assert lib.fmi2SetReal(c, one(10), 1, (ctypes.c_double * 1)(1.2e-4)) == 0  # x0
    assert lib.fmi2EnterInitializationMode(c) == 0
    assert lib.fmi2GetReal(c, one(1), 1, value) == 0 and value[0] == 1.2e-4  # x at the release
    assert lib.fmi2ExitInitializationMode(c) == 0
    assert lib.fmi2DoStep(c, 0.0, 1e-3, 1) == 0
    assert lib.fmi2DoStep(c, 0.0, 1e-3, 1) == 3  # not where the FMU is
    assert lib.fmi2DoStep(c, 1e-3, 1e12, 1) == 3  # too long a step, refused
    assert lib.fmi2DoStep(c, 1e-3, 1e-3, 1) == 0  # and the FMU goes on
    assert lib.fmi2CancelStep(c) == 3
    assert lib.fmi2FreeFMUstate(c, None) == 0
    state = ctypes.c_void_p()
    assert lib.fmi2GetFMUstate(c, ctypes.byref(state)) == 3
    assert lib.fmi2Terminate(c) == 0
    assert lib.fmi2Reset(c) == 0
    lib.fmi2FreeInstance(c)
    lib.fmi2FreeInstance(None)
