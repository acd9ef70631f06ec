# Type stubs of the roughscan module (python/bind_*.cpp; docs/python.md).
import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike[str]]
_Floats = npt.ArrayLike

def analyze(
    x_m: _Floats,
    z_m: _Floats,
    scales_m: Optional[Sequence[float]] = None,
    detrend: str = "ls",
    name: str = "array",
) -> dict[str, Any]:
    """Multiscale detrended roughness of one profile, as `roughscan analyze` computes it."""

def extract_stripe(
    image: npt.NDArray[Any],
    background: Optional[npt.NDArray[Any]] = None,
    window: Optional[str] = None,
    extraction: str = "cog",
) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.float64], npt.NDArray[np.float32]]:
    """(rows, col_px, confidence) of the laser stripe, as `roughscan stripe` finds it."""

def extract_stripe_rows(
    difference: npt.NDArray[Any],
    col_offset: int = 0,
    extraction: str = "max",
    guard_px: int = 4,
    reject_weak_rows: bool = False,
    weak_row_confidence: float = 0.2,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float32]]:
    """core::ExtractStripe on a difference image: (col_px, confidence) per row."""

def run(
    scenario: Union[_Path, "Scenario"],
    overrides: dict[str, Any] = ...,
    out: Optional[_Path] = None,
    figures: bool = False,
) -> dict[str, Any]:
    """Runs a scenario end to end; returns the report as a dict."""

class MultiscaleVariance:
    def __init__(self, scales_m: Optional[Sequence[float]] = None, detrend: str = "ls") -> None: ...
    def compute(self, x_m: _Floats, z_m: _Floats) -> dict[str, Any]: ...
    @property
    def scales_m(self) -> list[float]: ...

class RunningAverage:
    def __init__(self, frames: int, scales: int) -> None: ...
    def add(self, variance_m2: _Floats) -> None: ...
    def mean(self) -> npt.NDArray[np.float64]: ...
    def reset(self) -> None: ...
    @property
    def count(self) -> int: ...

class Scenario:
    @staticmethod
    def load(path: _Path, overrides: dict[str, Any] = ...) -> "Scenario": ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def frames(self) -> int: ...
    @property
    def backend(self) -> str: ...
    @property
    def path(self) -> os.PathLike[str]: ...

class Frame:
    def __init__(
        self,
        image: npt.NDArray[np.uint8],
        index: int = 0,
        time_s: float = 0.0,
        laser_on: bool = True,
        pan_rad: float = 0.0,
        tilt_rad: float = 0.0,
    ) -> None: ...
    @property
    def image(self) -> npt.NDArray[np.uint8]: ...
    @property
    def index(self) -> int: ...
    @property
    def time_s(self) -> float: ...
    @property
    def laser_on(self) -> bool: ...
    @property
    def pan_rad(self) -> float: ...
    @property
    def tilt_rad(self) -> float: ...
    @property
    def exposure_s(self) -> float: ...
    @property
    def gain(self) -> float: ...
    @property
    def truth(self) -> Optional[dict[str, Any]]: ...

class Simulator:
    def __init__(self, scenario: Scenario) -> None: ...
    def capture(self) -> Optional[Frame]: ...
    def set_pan_tilt(self, pan_rad: float, tilt_rad: float) -> None: ...
    def set_laser(self, on: bool) -> None: ...
    def set_velocity(self, forward_m_s: float, turn_rad_s: float = 0.0) -> None: ...
    def true_profile(self, stripe: int, lateral_m: Sequence[float]) -> npt.NDArray[np.float64]: ...

class Profile:
    row: npt.NDArray[np.int32]
    col_px: npt.NDArray[np.float64]
    confidence: npt.NDArray[np.float32]
    lateral_m: npt.NDArray[np.float64]
    height_m: npt.NDArray[np.float64]

class Result:
    frame_index: int
    has_measurement: bool
    first_of_chain: bool
    motion_px: float
    motion_rows_px: float
    ground_motion_m: tuple[float, float]
    profiles: list[Profile]
    instant_variance_m2: npt.NDArray[np.float64]
    average_variance_m2: npt.NDArray[np.float64]
    stage_ms: dict[str, float]
    difference: Optional[list[npt.NDArray[np.uint16]]]

class Pipeline:
    def __init__(self, scenario: Scenario, debug_view: bool = False) -> None: ...
    def step(self, frame: Frame) -> Result: ...
    def reset(self) -> None: ...
    @property
    def stripe_windows(self) -> list[tuple[int, int, int, int]]: ...
    @property
    def scales_m(self) -> list[float]: ...
    def extract(
        self, difference: npt.NDArray[Any], stripe: int = 0
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float32]]: ...
    def triangulate(
        self,
        stripe: int,
        rows: npt.ArrayLike,
        col_px: _Floats,
        pan_rad: float = 0.0,
        tilt_rad: float = 0.0,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def variance(self, lateral_m: _Floats, height_m: _Floats) -> npt.NDArray[np.float64]: ...
