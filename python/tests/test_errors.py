"""Bad inputs raise typed exceptions carrying the library's message; nothing crashes."""

import math

import numpy as np
import pytest

import locomech
from locomech import (
    InvalidParameterError,
    LocomechError,
    RobotFileError,
    SingularShapeError,
    SlantCrossingError,
)
from conftest import ROBOTS


def test_hierarchy():
    for e in [InvalidParameterError, RobotFileError, SingularShapeError, SlantCrossingError]:
        assert issubclass(e, LocomechError)
    assert issubclass(LocomechError, Exception)


def test_singular_shape_same_message_as_cli(cli_error):
    with pytest.raises(SingularShapeError) as e:
        locomech.Snake().connection([0.3, 0.3])
    assert str(e.value) in cli_error("snake", "connection", "--shape", "0.3,0.3")
    with pytest.raises(SingularShapeError):
        locomech.Snake().dA([0.3, 0.3])


def test_slant_crossing_same_message_as_cli(cli_error):
    # a segment gait through the singular line α1 = α2 at a slant
    with pytest.raises(SlantCrossingError) as e:
        locomech.Snake().gait(amplitude=[0.5, 0.2], phase=0.0, center=[0.0, 0.0])
    assert "slant" in str(e.value)
    assert str(e.value) in cli_error("snake", "gait", "--amplitude", "0.5,0.2", "--phase", "0", "--center", "0,0")


def test_invalid_parameters():
    with pytest.raises(InvalidParameterError, match="R"):
        locomech.Snake(R=-1.0)
    with pytest.raises(InvalidParameterError, match="frame"):
        locomech.Snake(frame="tail")
    with pytest.raises(InvalidParameterError, match="not both"):
        locomech.Snake(R=1.0, R1=2.0)
    with pytest.raises(InvalidParameterError, match="2 numbers"):
        locomech.Snake().connection([0.1, 0.2, 0.3])
    with pytest.raises(InvalidParameterError, match="rtol"):
        locomech.Snake().gait(amplitude=[1, 1], phase=1.0, rtol=0.5)
    with pytest.raises(InvalidParameterError):
        locomech.Snake().gait(amplitude=[1, 1], phase=1.0, frequency=-1.0)
    with pytest.raises(InvalidParameterError, match="Ml"):
        locomech.Platform(Ml=0.0)
    with pytest.raises(InvalidParameterError):
        locomech.Beanie(k=-1.0)
    with pytest.raises(InvalidParameterError, match="platform"):
        locomech.Beanie().simulate(1.0, platform="wobbly", frequency=1.0)
    with pytest.raises(InvalidParameterError, match="frequency"):
        locomech.Beanie().simulate(1.0, platform="rotated-sine")
    with pytest.raises(InvalidParameterError, match="initial"):
        locomech.Beanie().simulate(1.0, initial={"speed": 1.0})
    with pytest.raises(InvalidParameterError, match="three forcing periods"):
        locomech.Beanie().sweep([0.1], t_end=10.0)
    with pytest.raises(InvalidParameterError, match="positive"):
        locomech.Beanie().sweep([1.0, -1.0], t_end=100.0)
    with pytest.raises(InvalidParameterError, match="same length"):
        locomech.Snake().gaits([0.1, 0.2], [0.1], 1.0)
    with pytest.raises(InvalidParameterError, match="two-joint"):
        locomech.Snake.from_file(ROBOTS / "four-link-snake.toml").gaits([0.1], [0.1], [1.0])
    with pytest.raises(InvalidParameterError, match="samples"):
        locomech.Platform().inputs([1, 1], 1.0, samples=1)
    with pytest.raises(InvalidParameterError, match="grid"):
        locomech.Snake().curvature(grid=1)
    with pytest.raises(InvalidParameterError, match="slice"):
        locomech.Snake().curvature(grid=5, slice=(1, 1))
    with pytest.raises(InvalidParameterError, match="harmonics"):
        locomech.Snake().fourier_gait([0, 0], [[1, 0]], [])
    with pytest.raises(InvalidParameterError, match="finite"):
        locomech.Snake().fourier_gait([0, 0], [[1, math.nan]], [[0, 1]])
    with pytest.raises(InvalidParameterError, match="cos rows"):
        locomech.Snake().fourier_gait([0, 0], [[1, 0, 0]], [[0, 1, 0]])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_inputs_raise(bad):
    s = locomech.Snake()
    with pytest.raises(InvalidParameterError, match="finite"):
        s.connection([bad, 0.1])
    with pytest.raises(InvalidParameterError, match="finite"):
        s.dA(np.array([0.1, bad]))
    with pytest.raises(InvalidParameterError, match="finite"):
        s.gait(amplitude=[bad, 1.0], phase=1.0)
    with pytest.raises(InvalidParameterError, match="finite"):
        s.gait(amplitude=[1.0, 1.0], phase=bad)
    with pytest.raises(InvalidParameterError, match="finite"):
        s.gait(amplitude=[1.0, 1.0], phase=1.0, frequency=bad)
    with pytest.raises(InvalidParameterError):
        locomech.Snake(R=bad)
    with pytest.raises(InvalidParameterError, match="finite"):
        s.curvature(grid=5, range=(bad, 1.0))
    p = locomech.Platform()
    with pytest.raises(InvalidParameterError, match="finite"):
        p.connection([0.1, bad])
    with pytest.raises(InvalidParameterError, match="finite"):
        p.drive([0.1, -0.3], bad, 1.0, 0.0, 1.0)
    with pytest.raises(InvalidParameterError, match="finite"):
        p.harmonic_balance([0.5, 0.5], bad)
    b = locomech.Beanie()
    with pytest.raises(InvalidParameterError, match="finite"):
        b.simulate(1.0, initial={"phi": bad})
    with pytest.raises(InvalidParameterError, match="finite"):
        b.sweep([1.0, bad], t_end=100.0)
    with pytest.raises(InvalidParameterError):
        locomech.Beanie(m=bad)


def test_bad_batch_rows_are_reported_not_raised():
    s = locomech.Snake()
    d, e = s.gaits([0.5, math.nan, 0.5, 0.5], [0.5, 0.5, 0.2, 0.5], [math.pi / 2, 1.0, 0.0, math.inf])
    assert e[0] is None
    assert "finite" in e[1]
    assert "slant" in e[2]
    assert "finite" in e[3]
    assert np.isfinite(d[0]).all()
    assert np.isnan(d[1:]).all()


def test_wrong_types():
    s = locomech.Snake()
    with pytest.raises(InvalidParameterError):
        s.connection("abc")
    with pytest.raises(InvalidParameterError):
        s.connection([[0.1, 0.2]])
    with pytest.raises(TypeError):
        s.curvature(grid="many")


def test_robot_files(tmp_path, cli_error):
    with pytest.raises(RobotFileError, match="cannot read"):
        locomech.Snake.from_file(tmp_path / "missing.toml")
    with pytest.raises(RobotFileError, match="folder"):
        locomech.Snake.from_file(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "chain"\nlinks = 3\n')
    with pytest.raises(RobotFileError) as e:
        locomech.Snake.from_file(bad)
    assert str(e.value) in cli_error("snake", "connection", "--robot", bad, "--shape", "0,1")
    with pytest.raises(RobotFileError, match="mechanical"):
        locomech.Snake.from_file(ROBOTS / "beanie.toml")
    with pytest.raises(RobotFileError, match="platform"):
        locomech.Platform.from_file(ROBOTS / "three-link-snake.toml")
    with pytest.raises(RobotFileError, match="mechanical"):
        locomech.Beanie.from_file(ROBOTS / "three-link-snake.toml")
    with pytest.raises(RobotFileError, match="other than the paper's beanie"):
        locomech.Beanie.from_file(ROBOTS / "chaplygin-sleigh.toml")
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (2 << 20))
    with pytest.raises(RobotFileError, match="larger"):
        locomech.Snake.from_file(big)


def test_platform_needs_two_joints():
    p = locomech.Platform.from_file(ROBOTS / "snake-on-platform.toml")
    if p.joints != 2:
        with pytest.raises(InvalidParameterError, match="two-joint"):
            p.drive([0.1, 0.2], 1.0, 1.0, 0.0, 1.0)


def test_optimize_bad_settings():
    s = locomech.Snake()
    for kwargs, match in [
        (dict(objective="z", order=1, bound=1.0), "objective"),
        (dict(objective="target", order=1, bound=1.0), "target"),
        (dict(objective="x", order=1, bound=1.0, target=(1, 0, 0)), "target"),
        (dict(objective="x", order=1, bound=-1.0), "bound"),
        (dict(objective="x", order=0, bound=1.0), "order"),
        (dict(objective="x", order=1, bound=math.nan), "bound"),
        (dict(objective="efficiency", order=1, bound=1.0, metric=[[1.0]]), "metric"),
        (dict(objective="efficiency", order=1, bound=1.0, metric=[[1.0, 2.0], [2.0, 1.0]]), "positive definite"),
        (dict(objective="target", order=1, bound=1.0, target=(50, 0, 0)), "not reached"),
        (dict(objective="x", order=1, bound=0.3), "no starting gait"),
    ]:
        with pytest.raises(InvalidParameterError, match=match):
            s.optimize(**kwargs)
