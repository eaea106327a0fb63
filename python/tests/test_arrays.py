"""dtypes and shapes of every result, and the inputs accepted."""

import math

import numpy as np
import pytest

import locomech
from conftest import ROBOTS


def f64(a, shape):
    assert isinstance(a, np.ndarray), type(a)
    assert a.dtype == np.float64
    assert a.shape == shape, a.shape


def test_snake_shapes():
    s = locomech.Snake()
    f64(s.connection([0.5, -0.5]), (3, 2))
    f64(s.dA(np.array([0.5, -0.5])), (3,))
    f64(s.bracket((0.5, -0.5)), (3,))
    f64(s.lengths, (3,))
    c = s.curvature(grid=9)
    f64(c["axis"], (9,))
    f64(c["neg_dA"], (9, 9, 3))
    g = s.gait(amplitude=[0.5, 0.5], phase=math.pi / 2, samples=50)
    for k in ["displacement", "loop_integral"]:
        f64(g[k], (3,))
    f64(g["t"], (51,))
    f64(g["shape"], (51, 2))
    f64(g["pose"], (51, 3))
    assert isinstance(g["rhs_evals"], int)
    assert isinstance(g["stokes_note"], str)
    g0 = s.gait(amplitude=[0.5, 0.5], phase=math.pi / 2, samples=0)
    f64(g0["pose"], (0, 3))


def test_inputs_of_any_kind():
    s = locomech.Snake()
    ref = s.connection([0.5, -0.5])
    for shape in ([0.5, -0.5], (0.5, -0.5), np.array([0.5, -0.5]), np.array([0.5, -0.5], dtype=np.float32),
                  np.array([1, -1]) / 2):
        np.testing.assert_array_equal(s.connection(shape), ref)
    # integers and numpy scalars as numbers
    a = s.gait(amplitude=[1, 1], phase=np.float64(1.0), samples=0)
    b = s.gait(amplitude=[1.0, 1.0], phase=1.0, samples=0)
    np.testing.assert_array_equal(a["displacement"], b["displacement"])


def test_more_joints_shapes():
    s = locomech.Snake.from_file(ROBOTS / "four-link-snake.toml")
    f64(s.connection([0.1, 0.2, 0.3]), (3, 3))
    f64(s.dA([0.1, 0.2, 0.3]), (3, 3))
    assert s.pairs == [(1, 2), (1, 3), (2, 3)]
    g = s.gait(amplitude=[0.15, 0.15, 0.15], phase=[1.0, 2.0], center=[0.5, -0.1, -0.7], samples=10)
    f64(g["shape"], (11, 3))


def test_batch_shapes():
    s = locomech.Snake()
    b = np.linspace(0.2, 1.0, 7)
    d, e = s.gaits(b, b, math.pi / 2)
    f64(d, (7, 3))
    assert e.dtype == object and e.shape == (7,)
    assert all(x is None for x in e)
    # scalars everywhere: one gait
    d1, _ = s.gaits(0.5, 0.5, math.pi / 2)
    f64(d1, (1, 3))
    np.testing.assert_array_equal(d1[0], s.gait(amplitude=[0.5, 0.5], phase=math.pi / 2, samples=0)["displacement"])
    d0, e0 = s.gaits(np.array([]), np.array([]), np.array([]))
    f64(d0, (0, 3))
    assert e0.shape == (0,)


def test_batch_rows_equal_single_gaits():
    s = locomech.Snake()
    # equal amplitudes about centres on the line α1 = α2: removable crossings only
    b1 = np.array([0.3, 0.6, 0.9])
    b2 = b1
    ph = np.array([math.pi / 2, math.pi / 3, -math.pi / 2])
    c1 = np.array([0.0, 0.05, -0.05])
    d, e = s.gaits(b1, b2, ph, c1, c1, frequency=2.0, rtol=1e-9)
    assert all(x is None for x in e), e
    for k in range(3):
        g = s.gait(amplitude=[b1[k], b2[k]], phase=ph[k], center=[c1[k], c1[k]], frequency=2.0, rtol=1e-9, samples=0)
        np.testing.assert_array_equal(d[k], g["displacement"])


def test_platform_shapes():
    p = locomech.Platform()
    c = p.connection([0.5, -0.2])
    f64(c["A_ext"], (2, 2))
    f64(c["dA_ext"], (2,))
    i = p.inputs([1, 1], 1.5, samples=10)
    f64(i["t"], (11,))
    f64(i["shape"], (11, 2))
    f64(i["velocity"], (11, 2))
    f64(i["mean_velocity"], (2,))
    d = p.drive([0.3, -0.5], 0.2, 2.0, 1.0, 1.0, dt=0.1)
    n = len(d["t"])
    f64(d["shape"], (n, 2))
    f64(d["pose"], (n, 3))
    f64(d["input"], (n, 2))


def test_beanie_shapes():
    b = locomech.Beanie()
    s = b.simulate(2.0, initial={"phi": 1.0})
    f64(s["t"], (101,))
    f64(s["state"], (101, 12))
    for k in ["J_LT", "J_RW", "J_X", "J_Y", "energy"]:
        f64(s[k], (101,))
    assert len(s["state_names"]) == 12
    w = b.sweep(np.array([1.0, 1.2]), t_end=30.0)
    f64(w["omega"], (2,))
    f64(w["mean_J_LT"], (2,))
    assert w["rhs_evals"].dtype == np.int64
    st = b.stability()
    f64(st["jacobian"], (3, 3))
    f64(st["char_poly"], (4,))
    assert isinstance(st["routh_hurwitz"], bool)


def test_version():
    assert isinstance(locomech.__version__, str)


def test_abi3_extension_with_stubs():
    import locomech._locomech as ext
    from pathlib import Path

    assert Path(ext.__file__).name.endswith(".abi3.so"), ext.__file__
    pkg = Path(locomech.__file__).parent
    assert (pkg / "py.typed").is_file()
    stubs = (pkg / "_locomech.pyi").read_text()
    # every public name of the extension is typed
    for cls in [locomech.Snake, locomech.Platform, locomech.Beanie]:
        assert f"class {cls.__name__}:" in stubs
        for name in dir(cls):
            if not name.startswith("_"):
                assert f"def {name}(" in stubs, f"{cls.__name__}.{name} has no stub"
    for name in locomech.__all__:
        assert name in stubs, name
