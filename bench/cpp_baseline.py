"""The C++ baseline of the gait batch and the beanie sweep (shared/baselines/cpp, beside the repository).

Its `bench.cpp` (an allocation-free DOP853 and Boost.Odeint steppers) is compiled with
`g++ -std=c++17 -O3 -march=native -pthread` into bench/.cache/, and rebuilt when a source file
is newer than the binary. Building needs g++ and the Boost headers; when either is missing,
`build` raises `Unavailable` with the reason.

`bench gait dop853 THREADS REPS` and `bench beanie dop853q THREADS REPS` print one JSON object:
`times` (the wall time of every repetition of the whole workload, measured in the process,
threads started and joined inside the timing), `nfev` (the RHS calls of one repetition) and
the results, `g` per gait in gait order (k = 0..999, the row order of snake_batch.csv) or
`mean_JLT` per frequency. `dop853q` integrates J_LT as a ninth state instead of sampling
601 window nodes for Simpson's rule.
"""

import glob
import json
import os
import shutil
import subprocess

from compare_snake_batch import HERE, ROOT, BenchError, as_xyz, log, run_timed

DEFAULT_DIR = os.path.normpath(os.path.join(ROOT, "..", "shared", "baselines", "cpp"))
CACHE_DIR = os.path.join(HERE, ".cache")
CXXFLAGS = ["-std=c++17", "-O3", "-march=native", "-pthread"]
BOOST_PROBE = "#include <boost/numeric/odeint.hpp>\n"
NAME = "C++ DOP853 (in-process)"


class Unavailable(Exception):
    """The C++ baseline cannot be built here; the message says why."""


def cpu_count():
    """Logical CPUs this process may run on (what locomech's thread pool uses)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def build(src_dir=DEFAULT_DIR, cache_dir=CACHE_DIR):
    """Path of the compiled baseline, built first if it is missing or older than a source file."""
    main = os.path.join(src_dir, "bench.cpp")
    if not os.path.exists(main):
        raise Unavailable(f"{main} not found (pass --cpp-dir DIR)")
    sources = glob.glob(os.path.join(src_dir, "*.cpp")) + glob.glob(os.path.join(src_dir, "*.hpp"))
    exe = os.path.join(cache_dir, "cpp-bench")
    if os.path.exists(exe) and os.path.getmtime(exe) >= max(os.path.getmtime(s) for s in sources):
        return exe
    cxx = shutil.which("g++")
    if cxx is None:
        raise Unavailable("g++ not found")
    probe = subprocess.run([cxx, "-std=c++17", "-fsyntax-only", "-x", "c++", "-"], input=BOOST_PROBE,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if probe.returncode != 0:
        raise Unavailable("the Boost headers are missing (`#include <boost/numeric/odeint.hpp>` does not compile; "
                          "`apt-get install libboost-dev` installs them)")
    os.makedirs(cache_dir, exist_ok=True)
    partial = exe + ".partial"
    cmd = [cxx] + CXXFLAGS + ["-o", partial, "bench.cpp"]
    log(f"building the C++ baseline in {src_dir}: " + " ".join(cmd))
    proc = subprocess.run(cmd, cwd=src_dir, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise Unavailable(f"`{' '.join(cmd)}` failed: {proc.stderr.strip()[-500:]}")
    os.replace(partial, exe)
    return exe


def compiler_version():
    try:
        proc = subprocess.run(["g++", "-dumpfullversion"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                              text=True)
    except OSError:
        return "g++"
    return f"g++ {proc.stdout.strip()}" if proc.returncode == 0 else "g++"


def run(exe, workload, method, reps, result_key, n):
    """Run one workload in one process: (the `times` of every repetition, nfev, results, command)."""
    cmd = [exe, workload, method, str(cpu_count()), str(reps)]
    log("running: " + " ".join(cmd))
    _, stdout = run_timed(cmd)
    try:
        info = json.loads(stdout)
        times, nfev, values = info["times"], info["nfev"], info[result_key]
    except (json.JSONDecodeError, KeyError) as e:
        raise BenchError(f"the C++ baseline printed no JSON object with times, nfev and {result_key} ({e})") from e
    if len(values) != n:
        raise BenchError(f"the C++ baseline returned {len(values)} results, expected {n}")
    for i, t in enumerate(times):
        log(f"  C++ repetition {i + 1}/{reps}: {t:.4f} s (in-process)")
    return times, nfev, values, " ".join(cmd)


def result(times, nfev, command, **values):
    """A result in the format of the comparison scripts; `walls` are the in-process times."""
    return {"name": NAME, "walls": times, "nfev": nfev, "inner": min(times),
            "inner_note": f"in-process, {cpu_count()} threads", "command": command, **values}


def bench_snake(exe, reps, n_gaits):
    """The gait batch with the C++ DOP853, gaits on all CPUs."""
    times, nfev, g, command = run(exe, "gait", "dop853", reps, "g", n_gaits)
    return result(times, nfev, command, disps=[as_xyz(d) for d in g])


def bench_beanie(exe, reps, n_freq):
    """The beanie sweep with the C++ DOP853 and the J_LT quadrature (`dop853q`), frequencies on all CPUs."""
    times, nfev, means, command = run(exe, "beanie", "dop853q", reps, "mean_JLT", n_freq)
    return result(times, nfev, command, means=[float(m) for m in means])
