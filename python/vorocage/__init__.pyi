from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

BoxLike = Union[None, float, Sequence[float], npt.ArrayLike, Any]

class Cells:
    volumes: npt.NDArray[np.float64]
    offsets: Optional[npt.NDArray[np.int64]]
    indices: Optional[npt.NDArray[np.int64]]
    areas: Optional[npt.NDArray[np.float64]]
    def __len__(self) -> int: ...
    @property
    def bounded(self) -> npt.NDArray[np.bool_]: ...
    def neighbours(self, i: int) -> npt.NDArray[np.int64]: ...

def cells(
    points: npt.ArrayLike,
    box: BoxLike = None,
    radii: Optional[npt.ArrayLike] = None,
    neighbours: bool = True,
    areas: bool = False,
    threads: Optional[int] = None,
) -> Cells: ...
def analyze(
    points: npt.ArrayLike,
    box: BoxLike = None,
    diameters: Optional[npt.ArrayLike] = None,
    contact_tol: Optional[float] = None,
    margin: Optional[float] = None,
    soft: bool = False,
    bootstrap: Optional[int] = None,
    threads: Optional[int] = None,
    cells: Optional[str] = None,
) -> dict[str, Any]: ...
def ensemble(
    method: str,
    dim: int = 3,
    clusters: Optional[int] = None,
    seed: Optional[int] = None,
    shells: Optional[int] = None,
    threads: Optional[int] = None,
    bootstrap: Optional[int] = None,
    **method_options: Any,
) -> dict[str, Any]: ...
def cluster(
    method: str,
    seed: Optional[int] = None,
    index: int = 0,
    dim: int = 3,
    shells: Optional[int] = None,
) -> dict[str, npt.NDArray[Any]]: ...
def packing(
    n: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    bidisperse: Optional[tuple[float, float]] = None,
    lognormal: Optional[float] = None,
    diameters: Optional[npt.ArrayLike] = None,
) -> dict[str, Any]: ...
def verify() -> list[dict[str, Any]]: ...
