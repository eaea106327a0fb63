"""numbalsoda's `dop853` and the `lsoda_sig` RHS signature, for the numba baselines.

Importing the `numbalsoda` package also compiles its `solve_ivp` driver, which the baselines do
not use and which costs seconds per process. By default this module loads only the package's
dop853 driver module; with `--package-import` on the command line it does the plain
`from numbalsoda import dop853, lsoda_sig` instead (identical results, slower start-up).
"""

import importlib.util
import os
import sys

from numba import types

PACKAGE_IMPORT = "--package-import" in sys.argv[1:]

if PACKAGE_IMPORT:
    from numbalsoda import dop853, lsoda_sig  # noqa: F401
else:
    # Same signature as numbalsoda.lsoda_sig: void(double t, double* u, double* du, double* p).
    lsoda_sig = types.void(types.double, types.CPointer(types.double), types.CPointer(types.double),
                           types.CPointer(types.double))
    _pkg = importlib.util.find_spec("numbalsoda")  # locates the package without executing it
    if _pkg is None or not _pkg.submodule_search_locations:
        sys.exit("numbalsoda is not installed (pip install numbalsoda)")
    _spec = importlib.util.spec_from_file_location(
        "numbalsoda_driver_dop853", os.path.join(list(_pkg.submodule_search_locations)[0], "driver_dop853.py")
    )
    _mod = importlib.util.module_from_spec(_spec)
    _spec.loader.exec_module(_mod)
    dop853 = _mod.dop853
