"""Type stubs of the quell extension module (quell._quell, re-exported here)."""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Protocol, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Placement = List[int]
"""0-based indices into the study's candidate list, ascending."""

class QuellError(Exception):
    """Base of the errors quell raises."""

class ConfigError(QuellError):
    """A study config that cannot be used."""

    path: str
    """The JSON path of the offending value (``.`` for the whole document)."""

class RiccatiError(QuellError):
    """No certified Riccati solution: not stabilisable, no convergence, unstable loop."""

def zoh(
    a: ArrayLike, b: ArrayLike, dt: float
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Zero-order hold of dx/dt = A x + B u at dt: (ad, bd)."""

def dlqr(
    a: ArrayLike, b: ArrayLike, q: ArrayLike, r: ArrayLike
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.complex128]]:
    """Discrete LQR: (K, S, E), u = -K x, S the Riccati solution, E the closed-loop eigenvalues."""

def dare(a: ArrayLike, b: ArrayLike, q: ArrayLike, r: ArrayLike) -> npt.NDArray[np.float64]:
    """The stabilising solution X of the discrete algebraic Riccati equation."""

Config = Union[Dict[str, Any], str, "os.PathLike[str]"]

def run_study(
    config: Config, out: Union[None, str, "os.PathLike[str]"] = None, progress: bool = False
) -> Dict[str, Any]:
    """Runs a study; returns results.json as a dict; with out, writes the CLI's outputs."""

class Design:
    """One placement's design (arrays are copies)."""

    locations: List[int]
    a: npt.NDArray[np.float64]
    b: npt.NDArray[np.float64]
    c: npt.NDArray[np.float64]
    dt: float
    k: npt.NDArray[np.float64]
    p: npt.NDArray[np.float64]
    closed_loop: npt.NDArray[np.float64]
    cost: float
    spectral_radius: float
    riccati_residual: float
    criteria: Dict[str, Optional[float]]

class Model:
    """A study's model M q'' + C q' + K q = F u in the controller's coordinates."""

    kind: str
    dofs: int
    modal: bool
    natural_frequencies_hz: npt.NDArray[np.float64]
    modes: npt.NDArray[np.float64]
    mode_displacements: npt.NDArray[np.float64]
    modal_input: npt.NDArray[np.float64]
    mass: npt.NDArray[np.float64]
    damping: npt.NDArray[np.float64]
    stiffness: npt.NDArray[np.float64]
    displacement: npt.NDArray[np.float64]
    displacement_labels: List[str]
    warnings: List[str]

class Space:
    """The placements of a study as a strategy sees them."""

    @property
    def candidates(self) -> int: ...
    @property
    def count(self) -> int: ...
    @property
    def size(self) -> Optional[int]: ...
    def unrank(self, rank: int) -> Optional[Placement]: ...
    def rank(self, placement: Sequence[int]) -> Optional[int]: ...
    def neighbours(self, placement: Sequence[int]) -> List[Placement]: ...

class CriterionInput:
    """What a Python criterion receives for one placement."""

    closed_loop: npt.NDArray[np.float64]
    k: npt.NDArray[np.float64]
    p: npt.NDArray[np.float64]
    a_continuous: npt.NDArray[np.float64]
    b_continuous: npt.NDArray[np.float64]
    c: npt.NDArray[np.float64]
    initial_state: npt.NDArray[np.float64]
    samples: int

class Strategy(Protocol):
    """The plug-in contract of ``Study.run(strategy=...)``."""

    def ask(self, space: Space) -> Optional[Sequence[Sequence[int]]]: ...
    def tell(self, results: List[Tuple[Placement, float]]) -> None: ...

class Study:
    """A validated study: plant, designer and search space, built once."""

    def __init__(
        self,
        config: Config,
        *,
        mass: Optional[Any] = None,
        stiffness: Optional[Any] = None,
        influence: Optional[Any] = None,
        damping: Optional[Any] = None,
    ) -> None: ...
    def design(self, locations: Sequence[int]) -> Design: ...
    def run(
        self,
        strategy: Optional[Strategy] = None,
        *,
        out: Union[None, str, "os.PathLike[str]"] = None,
        progress: bool = False,
    ) -> Dict[str, Any]: ...
    def add_criterion(
        self,
        name: str,
        fn: Callable[[CriterionInput], float],
        sense: Literal["minimise", "maximise"] = "minimise",
        *,
        rank: bool = False,
    ) -> None: ...
    @property
    def model(self) -> Model: ...
    @property
    def candidates(self) -> List[int]: ...
    @property
    def criterion(self) -> str: ...
