"""hydroservo: a hydraulic positional servomechanism with hysteresis backlash and air in
its oil, from Python.

The loop is a linear element K/(s(Ts+1)) (incompressible oil, second order) or
K/(s(T²s²+2ζTs+1)) (air in the oil, third order) with a backlash of half-width h in its
feedback path. The engine is hydroservo's own (Rust): the exact piecewise-linear method,
whose switchings are located to round-off, or the paper's RK4.

Every result carries the command line's ``--json`` keys as attributes, computed by the
same code, so that ``hydroservo.critical(Plant.from_air(0.02), 20e-6).x0_critical`` is
``hydroservo-cli critical --v 0.02 --h 20e-6 --json``'s ``x0_critical`` to the last bit.
Units are SI throughout (m, s, Pa). Bad input raises ``ValueError`` with the engine's
message. docs/python.md has the whole guide.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Iterator, Optional, Sequence

import numpy as np

from . import _native

__all__ = [
    "Backlash",
    "Plant",
    "Result",
    "Run",
    "Table",
    "bode",
    "critical",
    "critical_many",
    "describing_function",
    "fit",
    "limit_cycle",
    "limit_cycle_many",
    "predict",
    "simulate",
    "tables",
]


def _wrap(value: Any) -> Any:
    """A result's value as it is read: a mapping as a Result, a list item by item."""
    if isinstance(value, dict):
        return Result(value)
    if isinstance(value, list):
        return [_wrap(v) for v in value]
    return value


class Result(Mapping):
    """A result with the command line's ``--json`` keys, read as attributes
    (``r.x0_critical``) or as keys (``r["x0_critical"]``); ``None`` where the CLI
    prints null. ``to_dict()`` gives the plain dict, equal to ``json.loads`` of the
    CLI's output. A key that is also a mapping method (``values``, ``keys``, ``items``,
    ``get``) is read as ``r["values"]``."""

    __slots__ = ("_data",)

    def __init__(self, data: dict) -> None:
        object.__setattr__(self, "_data", data)

    def __getattr__(self, name: str) -> Any:
        # Private and special names are never keys: pickle and copy look for them on an
        # instance whose slot is not yet filled.
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return _wrap(self._data[name])
        except KeyError:
            keys = ", ".join(self._data)
            raise AttributeError(f"this result has no {name!r}; its keys: {keys}") from None

    def __reduce__(self) -> tuple:
        return (Result, (self._data,))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a result is read-only")

    def __getitem__(self, key: str) -> Any:
        return _wrap(self._data[key])

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __dir__(self) -> list:
        return sorted(set(super().__dir__()) | set(self._data))

    def to_dict(self) -> dict:
        """The plain dict (a deep copy)."""
        import copy

        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        shown = ", ".join(f"{k}={v!r}" for k, v in self._data.items() if not isinstance(v, (dict, list)))
        return f"Result({shown})"


class Plant:
    """The linear element: ``Plant(K, T)`` is K/(s(Ts+1)) (second order),
    ``Plant(K, T, zeta)`` is K/(s(T²s²+2ζTs+1)) (third order); K in 1/s, T in s.
    ``Plant.from_air(v)`` computes K, T and ζ from the physical data at air ratio v
    (the paper's Table 1 formulas)."""

    __slots__ = ("order", "K", "T", "zeta", "v", "_json")

    order: int
    K: float
    T: float
    zeta: Optional[float]
    v: Optional[float]

    def __init__(self, K: float, T: float, zeta: Optional[float] = None, *, order: Optional[int] = None) -> None:
        if order is None:
            order = 2 if zeta is None else 3
        z = None if zeta is None else float(zeta)
        self._set(_native.plant(_order(order), float(K), float(T), z))

    @classmethod
    def from_air(cls, v: float, order: int = 3, **physical: float) -> "Plant":
        """The element at air volume ratio ``v`` (a fraction: 0.02 is 2 %) from the
        physical data: the defaults that reproduce Table 1, each overridden by a keyword
        of the command line's flags (p0, area, mass, volume, beta0, friction, pa, overlap,
        speed_gain; SI units). ``order=2`` gives the incompressible element."""
        plant = cls.__new__(cls)
        plant._set(_native.plant_from_air(float(v), _order(order), physical or None))
        return plant

    def _set(self, d: dict) -> None:
        self.order = d["order"]
        self.K = d["K"]
        self.T = d["T"]
        self.zeta = d["zeta"]
        self.v = d["v"]
        self._json = d

    @property
    def KT(self) -> float:
        """The nondimensional gain K·T."""
        return self._json["KT"]

    @property
    def hurwitz_margin(self) -> Optional[float]:
        """2ζ − K·T (third order): positive where the loop without play is stable."""
        return self._json["hurwitz_margin"]

    @property
    def stable(self) -> bool:
        """The loop without play is stable."""
        return self._json["stable"]

    def to_dict(self) -> dict:
        """``params --json``'s keys (v, order, T, zeta, two_zeta, K, KT, hurwitz_margin,
        stable)."""
        return dict(self._json)

    def _spec(self) -> tuple:
        return (self.order, self.K, self.T, 0.0 if self.zeta is None else self.zeta)

    def to_control(self) -> Any:
        """The element as a ``control.TransferFunction``: K/(s(T²s²+2ζTs+1)) or
        K/(s(Ts+1)). Needs python-control."""
        import control

        if self.order == 3:
            den = [self.T * self.T, 2.0 * self.zeta * self.T, 1.0, 0.0]
        else:
            den = [self.T, 1.0, 0.0]
        return control.tf([self.K], den)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Plant) and self._spec() == other._spec()

    def __hash__(self) -> int:
        return hash(self._spec())

    def __repr__(self) -> str:
        if self.order == 3:
            body = f"K={self.K!r}, T={self.T!r}, zeta={self.zeta!r}"
        else:
            body = f"K={self.K!r}, T={self.T!r}"
        air = "" if self.v is None else f"  # from v = {self.v!r}"
        return f"Plant({body}){air}"


def _spec(plant: Plant) -> tuple:
    if not isinstance(plant, Plant):
        raise TypeError(f"expected a hydroservo.Plant, got {type(plant).__name__}")
    return plant._spec()


def _array(values: Any, name: str) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers") from None
    return a


def _count(value: Any, name: str, lowest: int = 1, highest: int = 1_000_000) -> int:
    """A whole number in [lowest, highest], or ValueError."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lowest <= value <= highest:
        raise ValueError(f"{name} = {value!r}: expected a whole number from {lowest} to {highest}")
    return int(value)


def _threads(threads: Optional[int]) -> Optional[int]:
    return None if threads is None else _count(threads, "threads", 1, _native.MAX_THREADS)


def _order(order: Any) -> int:
    if isinstance(order, bool) or order not in (2, 3):
        raise ValueError(f"order = {order!r}: expected 2 or 3")
    return int(order)


def _flat(a: np.ndarray) -> np.ndarray:
    # Contiguous and aligned: an array unpickled on a Dask worker may be neither.
    return np.require(a.ravel(), dtype=np.float64, requirements=["C", "A"])


class Run:
    """One simulated run: ``t, x, y, z, xk, xa`` are float64 arrays (s; m, m/s, m/s²,
    m, m) at the samples, ``mode`` the backlash's state at each ("Up", "Down", "Gap", as the CLI's JSON),
    ``events`` the reversals and closures (the CLI's keys), ``stop`` how it ended and
    ``diverged`` whether the guard stopped it."""

    def __init__(self, plant: Plant, d: dict) -> None:
        self.plant = plant
        self.t: np.ndarray = d["t"]
        self.x: np.ndarray = d["x"]
        self.y: np.ndarray = d["y"]
        self.z: np.ndarray = d["z"]
        self.xk: np.ndarray = d["xk"]
        self.xa: np.ndarray = d["xa"]
        self.mode: list = d["mode"]
        self.events: list = [Result(e) for e in d["events"]]
        self.events_total: int = d["events_total"]
        self.stop: str = d["stop"]
        self.diverged: bool = d["diverged"]
        self.sample_interval: float = d["sample_interval"]
        self.h: float = d["h"]
        self.x0: float = d["x0"]
        self.xk0: float = d["xk0"]
        self.command: str = d["command"]

    def __len__(self) -> int:
        return len(self.t)

    def to_pandas(self) -> Any:
        """The samples as a ``pandas.DataFrame`` (t, x, y, z, xk, xa, mode)."""
        import pandas as pd

        return pd.DataFrame(
            {"t": self.t, "x": self.x, "y": self.y, "z": self.z, "xk": self.xk, "xa": self.xa, "mode": self.mode}
        )

    def events_to_pandas(self) -> Any:
        """The events as a ``pandas.DataFrame`` (t, kind, x, v, a, xk, xa)."""
        import pandas as pd

        return pd.DataFrame([e.to_dict() for e in self.events])

    def __repr__(self) -> str:
        return f"Run({len(self)} samples, {self.events_total} events, stop={self.stop!r})"


class Table(Mapping):
    """Columns of equal length as float64 arrays (NaN where the CLI prints null), keyed
    by the CLI's names; ``rows`` keeps each row as a Result where there are rows."""

    def __init__(self, columns: dict, rows: Optional[list] = None) -> None:
        self._columns = columns
        self.rows = rows

    def __getitem__(self, key: str) -> Any:
        return self._columns[key]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        columns = self.__dict__.get("_columns", {})
        try:
            return columns[name]
        except KeyError:
            raise AttributeError(f"this table has no column {name!r}; its columns: {', '.join(columns)}") from None

    def __reduce__(self) -> tuple:
        return (Table, (self._columns, self.rows))

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    def to_pandas(self) -> Any:
        """The columns as a ``pandas.DataFrame``."""
        import pandas as pd

        return pd.DataFrame({k: np.ravel(v) for k, v in self._columns.items()})

    def __repr__(self) -> str:
        return f"Table({', '.join(self._columns)})"


def simulate(
    plant: Plant,
    h: float,
    x0: float,
    t_end: float,
    sample: float,
    command: Optional[str] = None,
    method: str = "exact",
    start: str = "below",
    dt: Optional[float] = None,
    xk0: Optional[float] = None,
) -> Run:
    """Simulates the loop with play ``h`` from ``x0`` at rest for ``t_end`` seconds,
    sampled every ``sample`` seconds. ``command`` is the command x_a(t) as the app's
    links write it ("step:1e-4", "ramp:0.01", "sine:1e-4:50"); ``method`` "exact" or
    "rk4" (step ``dt``, default T/20); ``start`` the backlash's state at the release
    ("below": x_k = x0 − h, "above", "centred"), or ``xk0`` its output."""
    d = _native.simulate(
        _spec(plant), float(h), float(x0), float(t_end), float(sample), command, method, dt, start,
        None if xk0 is None else float(xk0),
    )
    return Run(plant, d)


def critical(plant: Plant, h: float, start: str = "below", method: str = "exact", dt: Optional[float] = None, tol: float = 1e-9) -> Result:
    """The third-order loop's critical initial displacement and critical oscillation
    (``critical --json``): x0_critical, amplitude_critical, period, x0_critical_ratio,
    amplitude_ratio, orbit, hurwitz_margin, diverges_below, reason."""
    return Result(_native.critical(_spec(plant), float(h), start, method, dt, float(tol)))


def limit_cycle(plant: Plant, h: float) -> Result:
    """The second-order loop's limit cycle (``limit-cycle --json``): amplitude, period,
    stable, multiplier, amplitude_ratio, KT, reason."""
    return Result(_native.limit_cycle(_spec(plant), float(h)))


def bode(plant: Plant, h: float, amplitude: float, freqs: Sequence[float], x0: float = 0.0, start: str = "below", threads: Optional[int] = None) -> Table:
    """The closed loop's response to a sine command of ``amplitude`` (m) at each
    frequency of ``freqs`` (Hz), as ``bode --json``: per frequency the simulated
    fundamental (gain, phase_deg; NaN where it did not settle), the linear loop's
    (linear_gain, linear_phase_deg) and every describing-function solution (in
    ``rows[i].df``). Frequencies run on every core (or ``threads``)."""
    f = _flat(_array(freqs, "freqs"))
    rows = _native.bode(_spec(plant), float(h), float(amplitude), f, float(x0), start, _threads(threads))
    numeric = ["f", "amplitude", "gain", "phase_deg", "change", "periods", "linear_gain", "linear_phase_deg"]
    columns = {k: np.array([np.nan if r[k] is None else r[k] for r in rows], dtype=np.float64) for k in numeric}
    columns["settled"] = np.array([r["settled"] for r in rows], dtype=bool)
    columns["steady"] = np.array([r["steady"] for r in rows], dtype=object)
    columns["period_multiple"] = np.array([np.nan if r["period_multiple"] is None else r["period_multiple"] for r in rows])
    return Table(columns, [Result(r) for r in rows])


def fit(
    t: Sequence[float],
    x: Sequence[float],
    order: int = 3,
    by_hand: bool = False,
    start: str = "below",
    starts: int = 5,
    command: Optional[str] = None,
    profile: bool = False,
    threads: Optional[int] = None,
    name: str = "record",
    **physical: float,
) -> Result:
    """Fits h, v (or K, T, ζ with ``by_hand=True`` or ``order=2``) and x0 to a measured
    release x(t) (``fit --json``): the estimates, ``std`` (one σ per key, None where the
    record does not determine it), rms, noise, notes. With ``profile=True`` (or a
    ``command`` the record followed) the record is fitted as the CLI's joint fit of one
    record, whose ``profile`` holds the 68 % and 95 % profile-likelihood intervals;
    ``name`` is the record's name there (the CLI names a record by its file)."""
    if physical and (order == 2 or by_hand):
        raise ValueError(
            f"{', '.join(physical)}: physical data is for the fit by air ratio (order 3, by_hand=False)"
        )
    tt, xx = _flat(_array(t, "t")), _flat(_array(x, "x"))
    return Result(
        _native.fit_record(
            tt, xx, _order(order), bool(by_hand), start, _count(starts, "starts", 1, 1000), command, bool(profile),
            physical or None, _threads(threads), name
        )
    )


def describing_function(h: float, A: Any) -> Any:
    """The backlash's describing function N(A) (complex; 0 for A ≤ h) at amplitudes
    ``A`` (m), play ``h``. The same function as python-control's
    ``friction_backlash_nonlinearity(2*h)``, whose argument is the whole gap."""
    h = float(h)
    if not (np.isfinite(h) and h > 0):
        raise ValueError(f"h = {h}: expected a positive half-width in m")
    a = _array(A, "A")
    pairs = _native.describing_function(_flat(a / h))
    out = np.array([complex(re, im) for re, im in pairs], dtype=complex).reshape(a.shape)
    return out[()] if out.shape == () else out


def predict(plant: Plant) -> list:
    """Every harmonic-balance (describing-function) solution of the loop: A/h
    (amplitude_ratio), ω·T (omega_tau), period (s) and whether it is stable by Loeb's
    criterion; the smallest amplitude first."""
    return [Result(p) for p in _native.predict(_spec(plant))]


def tables(values: str = "runs") -> list:
    """Every table of the paper (1, 3, 4, 5, 6) beside the model, as ``reproduce
    --json``: each with its rows (printed and computed values, relative errors) and
    notes. ``values`` "runs" or "table1": the third-order values of Tables 4–6."""
    return [Result(t) for t in _native.tables(values)]


def critical_many(vs: Any, hs: Any, start: str = "below", tol: float = 1e-9, threads: Optional[int] = None, **physical: float) -> Table:
    """The critical x0 and amplitude at each air ratio of ``vs`` and play of ``hs``
    (broadcast together), third order from the physical data (keywords as
    ``Plant.from_air``). The GIL is released and the items run on every core (or
    ``threads``); each item equals ``critical(Plant.from_air(v), h)``. Columns
    x0_critical, amplitude_critical, period (NaN where there is none) and reason, in the
    broadcast shape."""
    v, h = np.broadcast_arrays(_array(vs, "vs"), _array(hs, "hs"))
    shape = v.shape
    d = _native.critical_many(_flat(v), _flat(h), start, float(tol), physical or None, _threads(threads))
    return _columns(d, shape)


def limit_cycle_many(K: Any, T: Any, h: Any, threads: Optional[int] = None) -> Table:
    """The second-order limit cycle at each (K, T, h) (broadcast together): the GIL
    released, on every core (or ``threads``); each item equals
    ``limit_cycle(Plant(K, T), h)``. Columns amplitude, period, multiplier (NaN where
    there is none) and reason, in the broadcast shape."""
    k, t, hh = np.broadcast_arrays(_array(K, "K"), _array(T, "T"), _array(h, "h"))
    shape = k.shape
    flat = [_flat(a) for a in (k, t, hh)]
    d = _native.limit_cycle_many(*flat, _threads(threads))
    return _columns(d, shape)


def _columns(d: dict, shape: tuple) -> Table:
    columns = {k: (np.asarray(v).reshape(shape) if k != "reason" else np.array(v, dtype=object).reshape(shape)) for k, v in d.items()}
    return Table(columns)


class Backlash:
    """The backlash of half-width ``h`` (m) as a python-control nonlinearity: pass it
    to ``control.describing_function`` and ``control.describing_function_response`` like
    python-control's own. Calling it runs the play (its output stays while the input
    moves within ±h of it); ``describing_function(A)`` is hydroservo's N(A), which equals
    python-control's ``friction_backlash_nonlinearity(2*h)`` (that class takes the whole
    gap b = 2h)."""

    def __init__(self, h: float) -> None:
        h = float(h)
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"h = {h}: expected a positive half-width in m")
        self.h = h
        self.center = 0.0

    def __call__(self, x: float) -> float:
        if x - self.center > self.h:
            self.center = x - self.h
        elif x - self.center < -self.h:
            self.center = x + self.h
        return self.center

    def _isstatic(self) -> bool:
        return False

    def describing_function(self, A: float) -> complex:
        """N(A) at amplitude ``A`` (m); 0 for A ≤ h."""
        if A < 0:
            raise ValueError("cannot evaluate describing function for A < 0")
        return complex(describing_function(self.h, float(A)))

    def __repr__(self) -> str:
        return f"Backlash(h={self.h!r})"
