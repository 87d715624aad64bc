# Type stubs of the duet module (the extension duet._duet), so editors complete names and check
# types. Shapes: F frames, P points (P_A of person A, P_B of person B), k PCA dimensions,
# n states. Positions are millimetres, world frame with Y up.
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
FloatArray = npt.NDArray[np.float64]
ClipLike = Union["Clip", npt.NDArray[np.floating[Any]]]
Pair = Union[Tuple["Clip", "Clip"], Mapping[str, Any]]
FitProgress = Callable[[int, int, float], object]

class Error(Exception): ...

class ParseError(Error, ValueError):
    path: str
    line: Optional[int]
    offset: Optional[int]
    expected: str
    lenient_could_read: bool

class DimensionError(Error, ValueError):
    expected: int
    got: int

class InvalidArgument(Error, ValueError): ...
class NumericalError(Error, ArithmeticError): ...
class IoError(Error, OSError): ...
class DuetWarning(UserWarning): ...

class Clip:
    def __init__(
        self,
        positions: npt.ArrayLike,
        point_names: Optional[Sequence[str]] = None,
        fps: float = 30.0,
    ) -> None: ...
    @property
    def positions(self) -> FloatArray: ...  # (F, P, 3), read-only
    @property
    def point_names(self) -> list[str]: ...
    @property
    def fps(self) -> float: ...
    @property
    def frames(self) -> int: ...
    @property
    def points(self) -> int: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def source(self) -> str: ...
    @property
    def missing(self) -> int: ...
    def __len__(self) -> int: ...
    def with_positions(self, positions: npt.ArrayLike) -> Clip: ...
    def fill_gaps(self) -> Clip: ...
    def resample(self, fps: float) -> Clip: ...
    def slice(self, first: int, count: Optional[int] = None) -> Clip: ...
    def select(self, point_names: Sequence[str]) -> Clip: ...

def read_motion(
    path: PathLike,
    unit: Optional[str] = None,
    *,
    lenient: bool = False,
    skeleton: Optional[str] = None,
    columns: Optional[str] = None,
    format: Optional[str] = None,
) -> Clip: ...
def write_motion(path: PathLike, clip: Clip) -> None: ...
def read_hhi(
    root: PathLike,
    action: Optional[str] = None,
    *,
    fps: float = 30.0,
    lenient: bool = False,
    people: Optional[Sequence[int]] = None,
) -> list[dict[str, Any]]: ...

class GaussianHmm:
    @staticmethod
    def fit(
        clips: Sequence[Clip],
        states: int,
        *,
        frame: str = "body",
        energy: float = 0.90,
        dims: Optional[int] = None,
        covariance: str = "full",
        iterations: int = 100,
        tol: float = 1e-5,
        seed: int = 1,
        threads: int = 1,
        fps: float = 30.0,
        progress: Optional[FitProgress] = None,
    ) -> GaussianHmm: ...
    @staticmethod
    def load(path: PathLike) -> GaussianHmm: ...
    def save(self, path: PathLike) -> None: ...
    @overload
    def score(self, clip: ClipLike) -> float: ...
    @overload
    def score(self, clip: ClipLike, per_frame: bool) -> Union[float, FloatArray]: ...
    def decode(self, clip: ClipLike) -> Tuple[float, npt.NDArray[np.int32]]: ...
    def posteriors(self, clip: ClipLike) -> FloatArray: ...  # (F, n)
    def project(self, clip: ClipLike) -> FloatArray: ...  # (F, k)
    @property
    def states(self) -> int: ...
    @property
    def dims(self) -> int: ...
    @property
    def point_names(self) -> list[str]: ...
    @property
    def fps(self) -> float: ...
    @property
    def frame(self) -> str: ...
    @property
    def covariance(self) -> str: ...
    @property
    def initial(self) -> FloatArray: ...  # (n,)
    @property
    def transition(self) -> FloatArray: ...  # (n, n)
    @property
    def means(self) -> FloatArray: ...  # (n, k)
    @property
    def covariances(self) -> FloatArray: ...  # (n, k, k)
    @property
    def pca_mean(self) -> FloatArray: ...  # (3P,)
    @property
    def pca_basis(self) -> FloatArray: ...  # (3P, k)
    @property
    def pca_eigenvalues(self) -> FloatArray: ...
    @property
    def training(self) -> dict[str, Any]: ...
    @property
    def report(self) -> dict[str, Any]: ...

class GeneratedFrame:
    @property
    def frame(self) -> int: ...
    @property
    def pose(self) -> FloatArray: ...  # (P_B, 3)
    @property
    def state(self) -> int: ...
    @property
    def training_frame(self) -> int: ...
    @property
    def latency_frames(self) -> int: ...

class ResponseStream:
    def push(self, frame: npt.ArrayLike) -> list[GeneratedFrame]: ...  # (P_A, 3) or (3 P_A,)
    def finish(self) -> list[GeneratedFrame]: ...
    @property
    def frames_pushed(self) -> int: ...

class DualModel:
    @staticmethod
    def fit(
        pairs: Sequence[Pair],
        states: Optional[int] = None,
        *,
        frame: Optional[str] = None,
        covariance: Optional[str] = None,
        energy: Optional[float] = None,
        dims: Optional[int] = None,
        separate_eigenspaces: bool = False,
        heading_frames: Optional[int] = None,
        transition_floor: float = 0.0,
        iterations: int = 50,
        tol: float = 1e-5,
        seed: int = 1,
        synthesis: Optional[str] = None,
        neighbours: Optional[int] = None,
        lag: Optional[float] = None,
        turned_copies: str = "missing",
        threads: int = 0,
        progress: Optional[Callable[[int, int], None]] = None,
    ) -> DualModel: ...
    @staticmethod
    def load(path: PathLike) -> DualModel: ...
    def save(self, path: PathLike) -> None: ...
    def respond(
        self,
        a: ClipLike,
        *,
        decoder: Optional[str] = None,
        window: Optional[int] = None,
        window_start: Optional[str] = None,
        latency_cap: Optional[int] = None,
        synthesis: Optional[str] = None,
        neighbours: Optional[int] = None,
        lag_frames: Optional[int] = None,
        within_state: Optional[bool] = None,
        trellis: Optional[str] = None,
        trellis_weight: Optional[float] = None,
        smooth: Union[str, Sequence[float], None] = "model",
        causal_smooth: bool = False,
        return_details: bool = False,
    ) -> Any: ...  # Clip, or (Clip, dict) with return_details
    def stream(
        self,
        *,
        decoder: Optional[str] = None,
        window: Optional[int] = None,
        window_start: Optional[str] = None,
        latency_cap: Optional[int] = None,
        synthesis: Optional[str] = None,
        neighbours: Optional[int] = None,
        lag_frames: Optional[int] = None,
        within_state: Optional[bool] = None,
        trellis: Optional[str] = None,
        trellis_weight: Optional[float] = None,
        smooth: Union[str, Sequence[float], None] = "model",
        causal_smooth: bool = False,
    ) -> ResponseStream: ...
    @property
    def states(self) -> int: ...
    @property
    def dims_a(self) -> int: ...
    @property
    def dims_b(self) -> int: ...
    @property
    def frame(self) -> str: ...
    @property
    def selection(self) -> Optional[dict[str, Any]]: ...
    @property
    def response(self) -> Optional[dict[str, Any]]: ...
    @property
    def fps(self) -> float: ...
    @property
    def point_names_a(self) -> list[str]: ...
    @property
    def point_names_b(self) -> list[str]: ...
    @property
    def initial(self) -> FloatArray: ...  # (n,)
    @property
    def transition(self) -> FloatArray: ...  # (n, n)
    @property
    def mean_b_pose(self) -> FloatArray: ...  # (3 P_B,)
    @property
    def training_b(self) -> FloatArray: ...  # (training frames, 3 P_B)
    @property
    def recorded_frames(self) -> int: ...  # the first rows of training_b; the rest turned copies
    @property
    def report(self) -> dict[str, Any]: ...

def evaluate_response(
    train: Union[DualModel, Sequence[Pair]],
    test: Sequence[Pair],
    *,
    states: Optional[int] = None,
    frame: Optional[str] = None,
    covariance: Optional[str] = None,
    energy: Optional[float] = None,
    dims: Optional[int] = None,
    separate_eigenspaces: bool = False,
    heading_frames: Optional[int] = None,
    transition_floor: float = 0.0,
    iterations: int = 50,
    tol: float = 1e-5,
    seed: int = 1,
    synthesis: Optional[str] = None,
    neighbours: Optional[int] = None,
    lag: Optional[float] = None,
    turned_copies: str = "missing",
    threads: int = 0,
    window: Optional[int] = None,
    window_start: Optional[str] = None,
    trellis: Optional[str] = None,
    trellis_weight: Optional[float] = None,
    smooth: Union[str, Sequence[float], None] = "model",
    causal_smooth: bool = False,
    cap: int = 2,
    progress: Optional[Callable[[int, int], None]] = None,
) -> dict[str, Any]: ...
def track(
    video: PathLike,
    camera: PathLike,
    model: Union[GaussianHmm, PathLike],
    *,
    silhouettes: bool = False,
    method: str = "horprasert",
    median_frames: int = 50,
    max_frames: int = 0,
    layers: int = 10,
    particles: int = 256,
    threads: int = 0,
    seed: int = 1,
    init: Optional[Tuple[float, float, float]] = None,
    fps: float = 30.0,
    vertices: bool = False,
    progress: Optional[Callable[[int, int], object]] = None,
) -> Any: ...  # Clip, or (Clip, Clip) with vertices
