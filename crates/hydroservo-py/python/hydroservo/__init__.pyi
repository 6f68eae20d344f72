# The public API of the package `hydroservo`, written by hand (docs/python.md says what
# each result holds). SI units: m, s, Pa; frequencies in Hz unless the name says rad.
from collections.abc import Iterator, Mapping, Sequence
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[float, Sequence[float], npt.NDArray[np.float64]]

class Result(Mapping[str, Any]):
    """A result with the command line's --json keys as attributes and keys."""
    def __init__(self, data: dict[str, Any]) -> None: ...
    def __getattr__(self, name: str) -> Any: ...
    def __getitem__(self, key: str) -> Any: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...

class Plant:
    """K/(s(Ts+1)) (order 2) or K/(s(T²s²+2ζTs+1)) (order 3)."""
    order: int
    K: float
    T: float
    zeta: Optional[float]
    v: Optional[float]
    def __init__(self, K: float, T: float, zeta: Optional[float] = None, *, order: Optional[int] = None) -> None: ...
    @classmethod
    def from_air(
        cls,
        v: float,
        order: int = 3,
        *,
        p0: float = ...,
        area: float = ...,
        mass: float = ...,
        volume: float = ...,
        beta0: float = ...,
        friction: float = ...,
        pa: float = ...,
        overlap: float = ...,
        speed_gain: float = ...,
    ) -> Plant: ...
    @property
    def KT(self) -> float: ...
    @property
    def hurwitz_margin(self) -> Optional[float]: ...
    @property
    def stable(self) -> bool: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_control(self) -> Any:
        """A control.TransferFunction."""

class Run:
    plant: Plant
    t: npt.NDArray[np.float64]
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    z: npt.NDArray[np.float64]
    xk: npt.NDArray[np.float64]
    xa: npt.NDArray[np.float64]
    mode: list[str]
    events: list[Result]
    events_total: int
    stop: str
    diverged: bool
    sample_interval: float
    h: float
    x0: float
    xk0: float
    command: str
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any:
        """A pandas.DataFrame of the samples."""
    def events_to_pandas(self) -> Any:
        """A pandas.DataFrame of the events."""

class Table(Mapping[str, npt.NDArray[Any]]):
    rows: Optional[list[Result]]
    def __getitem__(self, key: str) -> npt.NDArray[Any]: ...
    def __getattr__(self, name: str) -> npt.NDArray[Any]: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
    def to_pandas(self) -> Any: ...

class Backlash:
    """A python-control describing-function nonlinearity: the play of half-width h."""
    h: float
    center: float
    def __init__(self, h: float) -> None: ...
    def __call__(self, x: float) -> float: ...
    def describing_function(self, A: float) -> complex: ...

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
) -> Run: ...
def critical(
    plant: Plant, h: float, start: str = "below", method: str = "exact", dt: Optional[float] = None, tol: float = 1e-9
) -> Result: ...
def limit_cycle(plant: Plant, h: float) -> Result: ...
def bode(
    plant: Plant,
    h: float,
    amplitude: float,
    freqs: ArrayLike,
    x0: float = 0.0,
    start: str = "below",
    threads: Optional[int] = None,
) -> Table: ...
def fit(
    t: ArrayLike,
    x: ArrayLike,
    order: int = 3,
    by_hand: bool = False,
    start: str = "below",
    starts: int = 5,
    command: Optional[str] = None,
    profile: bool = False,
    threads: Optional[int] = None,
    name: str = "record",
    **physical: float,
) -> Result: ...
def describing_function(h: float, A: ArrayLike) -> Any: ...
def predict(plant: Plant) -> list[Result]: ...
def tables(values: str = "runs") -> list[Result]: ...
def critical_many(
    vs: ArrayLike, hs: ArrayLike, start: str = "below", tol: float = 1e-9, threads: Optional[int] = None, **physical: float
) -> Table: ...
def limit_cycle_many(K: ArrayLike, T: ArrayLike, h: ArrayLike, threads: Optional[int] = None) -> Table: ...
