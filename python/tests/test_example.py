"""The example script in examples/python/ runs headless and reproduces Fig. TL-ED's numbers."""

import math
import os
import subprocess
import sys

import numpy as np

import locomech
from conftest import ROOT


def test_tl_ed_example(tmp_path, cli):
    out = tmp_path / "tl-ed.png"
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "tl_ed.py"), "--out", str(out), "--grid", "61"],
        capture_output=True, text=True, env=env, cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the printed displacement is the CLI's for the figure's gait
    ref = cli("snake", "gait", "--amplitude", "1,1", "--phase", repr(-math.pi / 2))
    x, y = ref["displacement"][:2]
    assert f"({x:.6f}, {y:.6f}," in r.stdout
    # the figure's claims: d(−A)_y vanishes, d(−A) is symmetric under α1 ↔ α2 in x
    field = locomech.Snake().curvature(grid=61)["neg_dA"]
    ok = ~np.isnan(field[:, :, 0])
    assert np.nanmax(np.abs(field[:, :, 1])) < 1e-12
    np.testing.assert_allclose(field[:, :, 0][ok], field[:, :, 0].T[ok], rtol=1e-9, atol=1e-12)
