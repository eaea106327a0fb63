"""Every binding result against the command line's JSON on the same inputs, bit for bit."""

import csv
import json
import math

import numpy as np
import pytest

import locomech
from conftest import ROBOTS, ROOT

PI2 = math.pi / 2


def same(a, b):
    """Exact equality of nested numbers/arrays/None (NaN never appears in the CLI's JSON)."""
    if b is None:
        assert a is None
        return
    np.testing.assert_array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float))


@pytest.mark.parametrize("shape", [(0.5, -0.5), (1.2, 0.3), (-0.7, -1.4)])
def test_snake_connection(cli, shape):
    s = locomech.Snake()
    ref = cli("snake", "connection", "--shape", f"{shape[0]!r},{shape[1]!r}")
    same(s.connection(shape), ref["A"])
    same(s.dA(shape), ref["dA"])
    same(s.bracket(shape), ref["bracket"])
    same(s.lengths, ref["lengths"])
    assert s.frame == ref["frame"]


def test_snake_parameters(cli):
    s = locomech.Snake(R1=0.8, R2=1.0, R3=1.3, frame="middle")
    ref = cli("snake", "connection", "--shape", "0.4,-0.9", "--param", "R1=0.8,R2=1.0,R3=1.3", "--frame", "middle")
    same(s.connection([0.4, -0.9]), ref["A"])
    same(s.dA([0.4, -0.9]), ref["dA"])
    assert s.frame == "middle"
    r = locomech.Snake(R=2.0)
    same(r.connection([0.4, -0.9]), cli("snake", "connection", "--shape", "0.4,-0.9", "--param", "R=2")["A"])


def test_four_link_file(cli):
    path = ROBOTS / "four-link-snake.toml"
    s = locomech.Snake.from_file(path)
    assert s.joints == 3
    shape = [0.3, -0.2, 0.5]
    ref = cli("snake", "connection", "--robot", path, "--shape", "0.3,-0.2,0.5")
    same(s.connection(shape), ref["A"])
    same(s.dA(shape), ref["dA"])
    same(s.bracket(shape), ref["bracket"])
    assert [list(p) for p in s.pairs] == ref["pairs"]
    g = s.gait(amplitude=[0.15, 0.15, 0.15], phase=[1.0, 2.0], center=[0.5, -0.1, -0.7])
    gref = cli(
        "snake", "gait", "--robot", path, "--amplitude", "0.15,0.15,0.15", "--phase", "1,2", "--center", "0.5,-0.1,-0.7"
    )
    for key in ["displacement", "loop_integral", "stokes", "stokes_bracket"]:
        same(g[key], gref[key])
    assert g["stokes_note"] == gref["stokes_note"]


@pytest.mark.parametrize(
    "amplitude,phase,center,frequency,rtol",
    [
        ((1.0, 1.0), PI2, None, 1.0, 1e-10),
        ((0.3, 0.5), 1.0, (0.2, -0.4), 2.5, 1e-9),
        ((0.2, 0.2), PI2, (0.6, -0.6), 1.0, 1e-12),
    ],
)
def test_gait(cli, amplitude, phase, center, frequency, rtol):
    s = locomech.Snake()
    args = ["snake", "gait", "--amplitude", f"{amplitude[0]!r},{amplitude[1]!r}", "--phase", repr(phase)]
    args += ["--frequency", repr(frequency), "--rtol", repr(rtol)]
    if center is not None:
        args += ["--center", f"{center[0]!r},{center[1]!r}"]
    ref = cli(*args)
    g = s.gait(amplitude=amplitude, phase=phase, center=center, frequency=frequency, rtol=rtol)
    for key in ["displacement", "loop_integral", "stokes", "stokes_bracket"]:
        same(g[key], ref[key])
    assert g["stokes_note"] == ref["stokes_note"]
    assert g["stokes_status"] == ref["stokes_status"]
    assert g["rhs_evals"] == ref["rhs_evals"]
    assert len(g["crossings"]) == len(ref["crossings"])
    for c, r in zip(g["crossings"], ref["crossings"]):
        assert c["t"] == r["t"] and c["phase"] == r["phase"]
        same(c["shape"], r["shape"])
    # the trajectory closes on the displacement
    np.testing.assert_allclose(g["pose"][-1], g["displacement"], rtol=0, atol=1e-7)
    assert g["t"][-1] == pytest.approx(2 * math.pi / frequency)


def test_curvature(cli):
    s = locomech.Snake()
    ref = cli("snake", "curvature", "--grid", "21", "--range=-1.5,1.5")
    c = s.curvature(grid=21, range=(-1.5, 1.5))
    axis, field = c["axis"], c["neg_dA"]
    assert len(ref["points"]) == 21 * 21
    for k, p in enumerate(ref["points"]):
        i2, i1 = divmod(k, 21)
        assert [axis[i1], axis[i2]] == p["shape"]
        if p["neg_dA"] is None:
            assert np.isnan(field[i2, i1]).all()
        else:
            same(field[i2, i1], p["neg_dA"])


def test_curvature_slice(cli):
    path = ROBOTS / "four-link-snake.toml"
    s = locomech.Snake.from_file(path)
    ref = cli("snake", "curvature", "--robot", path, "--grid", "7", "--slice", "1,3", "--fix", "2=0.4")
    c = s.curvature(grid=7, slice=(1, 3), fix={2: 0.4})
    assert c["slice"] == (1, 3)
    for k, p in enumerate(ref["points"]):
        i2, i1 = divmod(k, 7)
        if p["neg_dA"] is None:
            assert np.isnan(c["neg_dA"][i2, i1]).all()
        else:
            same(c["neg_dA"][i2, i1], p["neg_dA"])


def test_batch_matches_cli_batch(cli, tmp_path):
    rows = list(csv.DictReader(open(ROOT / "bench" / "snake_batch.csv")))[:40]
    sub = tmp_path / "batch.csv"
    with open(sub, "w") as f:
        f.write("B1,B2,phase,c1,c2\n")
        for r in rows:
            f.write(f"{r['B1']},{r['B2']},{r['phase']},{r['c1']},{r['c2']}\n")
    ref = cli("snake", "gait", "--batch", sub, "--rtol", "1e-9")
    cols = {k: np.array([float(r[k]) for r in rows]) for k in ["B1", "B2", "phase", "c1", "c2"]}
    d, errors = locomech.Snake().gaits(cols["B1"], cols["B2"], cols["phase"], cols["c1"], cols["c2"], rtol=1e-9)
    assert all(e is None for e in errors)
    same(d, [r["displacement"] for r in ref])


def test_platform_connection(cli):
    p = locomech.Platform(R=1.2, Ml=0.8, Mp=2.0, J=0.05)
    params = ["--param", "R=1.2,Ml=0.8,Mp=2,J=0.05"]
    for heading in [None, 0.7]:
        args = ["platform", "connection", "--shape", "0.5,-0.2", *params]
        if heading is not None:
            args += ["--heading", "0.7"]
        ref = cli(*args)
        c = p.connection([0.5, -0.2], heading=heading)
        same(c["A_ext"], ref["A_ext"])
        same(c["dA_ext"], ref["dA_ext"])
        assert c["det"] == ref["det"] and c["det_normalised"] == ref["det_normalised"]
        assert c["total_mass"] == ref["total_mass"]


def test_platform_file(cli):
    path = ROBOTS / "snake-on-platform.toml"
    p = locomech.Platform.from_file(path)
    shape = ",".join(["0.3", "-0.4", "0.2", "0.1"][: p.joints])
    ref = cli("platform", "connection", "--robot", path, "--shape", shape)
    c = p.connection([float(x) for x in shape.split(",")])
    same(c["A_ext"], ref["A_ext"])
    same(c["dA_ext"], ref["dA_ext"])


def test_platform_inputs(cli):
    p = locomech.Platform()
    ref = cli("platform", "inputs", "--amplitude", "1,1", "--phase=-1.5708", "--center", "0.1,0.1", "--samples", "17")
    i = p.inputs([1.0, 1.0], -1.5708, center=[0.1, 0.1], samples=17)
    same(i["t"], [r["t"] for r in ref["series"]])
    same(i["shape"], [r["shape"] for r in ref["series"]])
    same(i["velocity"], [r["velocity"] for r in ref["series"]])
    same(i["mean_velocity"], ref["mean_velocity"])


def test_platform_drive(cli):
    p = locomech.Platform()
    args = ["--shape0=-0.6,-0.15", "--amplitude", "0.0005", "--frequency", "1", "--phase", "1.57", "--t-end", "20"]
    ref = cli("platform", "drive", *args, "--phase-rate", "0.0314", "--dt", "0.1")
    d = p.drive([-0.6, -0.15], amplitude=0.0005, frequency=1.0, phase=1.57, t_end=20.0, phase_rate=0.0314, dt=0.1)
    same(d["t"], [r["t"] for r in ref["series"]])
    same(d["shape"], [r["shape"] for r in ref["series"]])
    same(d["pose"], [r["pose"] for r in ref["series"]])
    same(d["input"], [r["input"] for r in ref["series"]])
    assert d["final"]["t"] == ref["final"]["t"]
    same(d["final"]["pose"], ref["final"]["pose"])
    assert (d["stopped"] is None) == (ref["stopped"] is None)


def test_harmonic_balance(cli):
    p = locomech.Platform()
    ref = cli("platform", "harmonic-balance", "--amplitude", "0.37,0.37", "--phase=-1.5708", "--center", "0.1,0.1")
    hb = p.harmonic_balance([0.37, 0.37], -1.5708, center=[0.1, 0.1])
    assert hb == ref


def test_beanie_simulate(cli):
    b = locomech.Beanie(m=1.2, k=2.0)
    ref = cli(
        "beanie", "simulate", "--param", "m=1.2,k=2", "--platform", "rotated-sine", "--amplitude", "0.5",
        "--frequency", "1.3", "--initial", "phi=0.5", "--t-end", "10", "--times", "0,2.5,5,10",
    )
    s = b.simulate(10.0, times=[0, 2.5, 5, 10], platform="rotated-sine", amplitude=0.5, frequency=1.3,
                   initial={"phi": 0.5})
    same(s["t"], [r["t"] for r in ref["samples"]])
    same(s["state"], [r["state"] for r in ref["samples"]])
    for k in ["J_LT", "J_RW", "J_X", "J_Y"]:
        same(s[k], [r["momenta"][k] for r in ref["samples"]])
    same(s["energy"], [r["energy"] for r in ref["samples"]])
    assert s["rhs_evals"] == ref["rhs_evals"]
    assert s["omega_nat"] == ref["omega_nat"] and s["omega_mod"] == ref["omega_mod"]


def test_beanie_sweep(cli):
    b = locomech.Beanie()
    ref = cli("beanie", "sweep", "--frequencies", "0.8:1.6:5", "--t-end", "40", "--initial", "phi=0.3")
    omegas = [p["omega"] for p in ref["points"]]
    s = b.sweep(omegas, t_end=40.0, initial={"phi": 0.3})
    same(s["omega"], omegas)
    same(s["mean_J_LT"], [p["mean_J_LT"] for p in ref["points"]])
    assert list(s["rhs_evals"]) == [p["rhs_evals"] for p in ref["points"]]
    np.testing.assert_array_equal(omegas, np.linspace(0.8, 1.6, 5))


def test_beanie_stability(cli):
    ref = cli("beanie", "stability", "--param", "C=0.5", "--phi0", "2")
    st = locomech.Beanie(C=0.5).stability(phi0=2.0)
    for k, v in ref.items():
        if isinstance(v, (list, float)):
            same(st[k], v)
        else:
            assert st[k] == v, k


def test_beanie_file(cli):
    path = ROBOTS / "beanie.toml"
    b = locomech.Beanie.from_file(path)
    ref = cli("beanie", "stability", "--robot", path)
    assert b.stability()["J_LT_inf"] == ref["J_LT_inf"]


@pytest.mark.parametrize("robot", [None, "four-link-snake.toml"])
def test_fourier_gait(cli, tmp_path, robot):
    if robot is None:
        s, args = locomech.Snake(), []
        spec = {"mean": [0.0, 0.0], "cos": [[1.0, 0.0]], "sin": [[0.0, -1.0]], "omega": 2.0}
    else:
        s, args = locomech.Snake.from_file(ROBOTS / robot), ["--robot", ROBOTS / robot]
        spec = {"mean": [0.5, -0.1, -0.7], "cos": [[0.15, 0.08, -0.06], [0.01, 0.0, 0.02]],
                "sin": [[0.0, 0.12, 0.14], [0.0, 0.01, 0.0]], "omega": 1.0}
    f = tmp_path / "gait.json"
    f.write_text(json.dumps(spec))
    ref = cli("snake", "gait", "--gait", f, *args)
    g = s.fourier_gait(spec["mean"], spec["cos"], spec["sin"], frequency=spec["omega"])
    for key in ["displacement", "loop_integral", "stokes", "stokes_bracket"]:
        same(g[key], ref[key])
    assert g["stokes_note"] == ref["stokes_note"]
    assert g["rhs_evals"] == ref["rhs_evals"]


def test_optimize(cli, tmp_path):
    s = locomech.Snake()
    o = s.optimize("x", 1, 1.0)
    ref = cli("gait", "optimize", "--objective", "x", "--order", "1", "--bound", "1.0")
    same(o["displacement"], ref["displacement"])
    assert o["gait"] == ref["gait"]
    for key in ["cost", "efficiency", "iterations", "converged", "stop", "residual"]:
        assert o[key] == ref[key], key
    assert [x["constraint"] for x in o["slacks"]] == [x["constraint"] for x in ref["slacks"]]
    # the optimum is a gait fourier_gait evaluates to the same displacement
    g = o["gait"]
    back = s.fourier_gait(g["mean"], g["cos"], g["sin"], frequency=g["omega"])
    np.testing.assert_allclose(back["displacement"], o["displacement"], rtol=0, atol=1e-8)


def test_optimize_target_and_metric(cli):
    s = locomech.Snake()
    goal = (0.5, 0.0, 0.0)
    o = s.optimize("target", 1, 1.0, target=goal)
    ref = cli("gait", "optimize", "--objective", "target", "--target", "0.5,0,0", "--order", "1", "--bound", "1.0")
    same(o["displacement"], ref["displacement"])
    assert o["residual"] == ref["residual"] and o["residual"] <= 1e-7
    # a metric given here costs as the same metric in a robot file
    m = [[2.0, 0.3], [0.3, 1.0]]
    e = s.optimize("efficiency", 1, 1.0, metric=m)
    assert e["converged"] and e["efficiency"] > 0
    plain = s.optimize("efficiency", 1, 1.0)
    assert e["efficiency"] != plain["efficiency"]
