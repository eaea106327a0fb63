"""locomech: geometric mechanics of planar locomotion, with numpy arrays in and out.

Robots:

* :class:`Snake` -- kinematic wheeled chains (the paper's three-link snake by default):
  connections, exterior derivatives, curvature maps, gaits one at a time or in parallel batches;
* :class:`Platform` -- a robot on a movable platform: the mechanical connection, the platform
  inputs of a gait, drives of a passive robot, harmonic balance;
* :class:`Beanie` -- the Chaplygin beanie on a platform: simulations, frequency sweeps, the
  passive stability result.

Every number comes from the Rust library through the same calls as the ``locomech`` command
line. Errors raise :class:`LocomechError` subclasses carrying the library's message.
"""

from ._locomech import (
    Beanie,
    InvalidParameterError,
    LocomechError,
    Platform,
    RobotFileError,
    SingularShapeError,
    SlantCrossingError,
    Snake,
    __version__,
)

__all__ = [
    "Beanie",
    "InvalidParameterError",
    "LocomechError",
    "Platform",
    "RobotFileError",
    "SingularShapeError",
    "SlantCrossingError",
    "Snake",
    "__version__",
]
