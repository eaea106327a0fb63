"""Type stubs of the extension module `locomech._locomech` (re-exported by `locomech`)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[float, Sequence[float], npt.NDArray[np.floating[Any]]]
FloatArray = npt.NDArray[np.float64]
Path = Union[str, "PathLike[str]"]

__version__: str

class LocomechError(Exception):
    """Base class of every error raised by locomech (the message is the library's)."""

class SingularShapeError(LocomechError):
    """The constraints do not determine the motion at this shape (a singular shape)."""

class InvalidParameterError(LocomechError):
    """A parameter or input is out of range, not finite, or of the wrong size."""

class SlantCrossingError(LocomechError):
    """The gait crosses the singular set at a slant, where the connection has a pole."""

class RobotFileError(LocomechError):
    """A robot file cannot be read or does not describe a usable robot of the asked kind."""

class Snake:
    """A kinematic wheeled chain (the paper's three-link snake by default); angles in radians,
    lengths in the links' units."""

    def __init__(
        self,
        R: Optional[float] = None,
        frame: str = "link1",
        *,
        R1: Optional[float] = None,
        R2: Optional[float] = None,
        R3: Optional[float] = None,
    ) -> None: ...
    @staticmethod
    def from_file(path: Path) -> "Snake": ...
    @property
    def joints(self) -> int: ...
    @property
    def lengths(self) -> FloatArray: ...
    @property
    def frame(self) -> str: ...
    @property
    def pairs(self) -> List[Tuple[int, int]]: ...
    def connection(self, shape: ArrayLike) -> FloatArray:
        """A at a shape: (3, joints), ξ = −A ḃ."""
    def dA(self, shape: ArrayLike) -> FloatArray:
        """dA at a shape: (3,) for two joints, (pairs, 3) for more."""
    def bracket(self, shape: ArrayLike) -> FloatArray:
        """[A_i, A_j] at a shape, laid out as dA."""
    def curvature(
        self,
        grid: int = 201,
        range: Optional[Tuple[float, float]] = None,
        slice: Optional[Tuple[int, int]] = None,
        fix: Optional[Mapping[int, float]] = None,
    ) -> Dict[str, Any]:
        """{"axis": (grid,), "neg_dA": (grid, grid, 3) [i_j, i_i, k], NaN where singular, "slice"}."""
    def gait(
        self,
        amplitude: ArrayLike,
        phase: ArrayLike,
        center: Optional[ArrayLike] = None,
        *,
        frequency: float = 1.0,
        rtol: float = 1e-10,
        samples: int = 100,
    ) -> Dict[str, Any]:
        """displacement, loop_integral, stokes, stokes_bracket (or None), stokes_note,
        stokes_status, crossings, rhs_evals, t (n,), shape (n, joints), pose (n, 3)."""
    def fourier_gait(
        self,
        mean: ArrayLike,
        cos: Sequence[Sequence[float]],
        sin: Sequence[Sequence[float]],
        *,
        frequency: float = 1.0,
        rtol: float = 1e-10,
        samples: int = 100,
    ) -> Dict[str, Any]:
        """A Fourier gait (the CLI's --gait FILE.json); the dict of gait()."""
    def optimize(
        self,
        objective: str,
        order: int,
        bound: float,
        *,
        clearance: float = 0.1,
        target: Optional[ArrayLike] = None,
        target_tol: float = 1e-7,
        max_iter: int = 3000,
        rtol: float = 1e-10,
        metric: Optional[ArrayLike] = None,
    ) -> Dict[str, Any]:
        """The optimal Fourier gait (the CLI's gait optimize): objective "x", "y", "theta",
        "efficiency" or "target"; the dict of gait optimize --format json."""
    def gaits(
        self,
        B1: ArrayLike,
        B2: ArrayLike,
        phase: ArrayLike,
        c1: Optional[ArrayLike] = None,
        c2: Optional[ArrayLike] = None,
        *,
        frequency: float = 1.0,
        rtol: float = 1e-10,
    ) -> Tuple[FloatArray, npt.NDArray[np.object_]]:
        """(displacement (n, 3), NaN rows where failed; errors (n,) of None or str)."""

class Platform:
    """A kinematic chain on a translating platform (the paper's three-link robot by default)."""

    def __init__(
        self,
        R: Optional[float] = None,
        Ml: float = 1.0,
        Mp: float = 1.0,
        J: float = 0.1,
        *,
        R1: Optional[float] = None,
        R2: Optional[float] = None,
        R3: Optional[float] = None,
    ) -> None: ...
    @staticmethod
    def from_file(path: Path) -> "Platform": ...
    @property
    def joints(self) -> int: ...
    @property
    def total_mass(self) -> float: ...
    def connection(self, shape: ArrayLike, heading: Optional[float] = None) -> Dict[str, Any]:
        """A_ext (2, joints), dA_ext, total_mass; det, det_normalised, invertible for two joints."""
    def inputs(
        self,
        amplitude: ArrayLike,
        phase: ArrayLike,
        center: Optional[ArrayLike] = None,
        samples: int = 100,
    ) -> Dict[str, Any]:
        """t (n,), shape (n, joints), velocity (n, 2), mean_velocity (2,)."""
    def drive(
        self,
        shape0: ArrayLike,
        amplitude: float,
        frequency: float,
        phase: float,
        t_end: float,
        *,
        phase_rate: float = 0.0,
        dt: float = 0.05,
    ) -> Dict[str, Any]:
        """t (n,), shape (n, 2), pose (n, 3), input (n, 2), final, stopped (None or a dict)."""
    def harmonic_balance(
        self, amplitude: ArrayLike, phase: float, center: Optional[ArrayLike] = None
    ) -> Dict[str, float]:
        """Theta, psi, C, a1, a2, residual_rms, net_rotation."""

class Beanie:
    """The Chaplygin beanie on a platform."""

    def __init__(
        self, m: float = 1.0, B: float = 1.0, C: float = 1.0, k: float = 1.0, a: float = 1.0, M: float = 1.0
    ) -> None: ...
    @staticmethod
    def from_file(path: Path) -> "Beanie": ...
    @property
    def omega_nat(self) -> float: ...
    @property
    def omega_mod(self) -> float: ...
    @property
    def params(self) -> Dict[str, float]: ...
    def simulate(
        self,
        t_end: float,
        *,
        times: Optional[ArrayLike] = None,
        platform: str = "passive",
        amplitude: Optional[float] = None,
        frequency: Optional[float] = None,
        initial: Optional[Mapping[str, float]] = None,
        rtol: float = 1e-10,
    ) -> Dict[str, Any]:
        """t (n,), state (n, 12), J_LT, J_RW, J_X, J_Y, energy (n,), state_names, omega_nat,
        omega_mod, rhs_evals."""
    def sweep(
        self,
        frequencies: ArrayLike,
        t_end: float,
        *,
        amplitude: float = 1.0,
        initial: Optional[Mapping[str, float]] = None,
        velocity_law: bool = False,
        rtol: float = 1e-8,
    ) -> Dict[str, Any]:
        """omega (n,), mean_J_LT (n,), rhs_evals (n,) int64, omega_nat, omega_mod, t_end, amplitude."""
    def stability(self, phi0: float = ...) -> Dict[str, Any]:
        """J_LT_inf, r_c, jacobian (3, 3), char_poly (4,), eigenvalues (n, 2), routh_hurwitz,
        hurwitz_determinant, constants."""
