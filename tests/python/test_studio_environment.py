"""The studio environment (issue 15): its shape and look, its files through OpenImageIO, the
`spmm environment studio` command, and that it rebuilds src/environment/studio.hdr byte for
byte."""

import os
from pathlib import Path

import numpy as np
import pytest

from spmm.cli import main
from spmm.core.studio_environment import (
    LUMINANCE,
    luminance_integral,
    solid_angles,
    studio_environment,
    texel_directions,
)
from spmm.errors import SPMMError
from spmm.io.environment_io import read_environment, write_environment

REPO = Path(__file__).resolve().parents[2]
COMMITTED = REPO / "src" / "environment" / "studio.hdr"


@pytest.fixture(scope="module")
def studio():
    return studio_environment(1024)


def test_shape_finite_positive_and_deterministic(studio):
    assert studio.shape == (512, 1024, 3) and studio.dtype == np.float32
    assert np.isfinite(studio).all() and studio.min() > 0
    assert np.array_equal(studio, studio_environment(1024))
    assert studio_environment(64).shape == (32, 64, 3)


@pytest.mark.parametrize("width", [15, 17, 0, 8, 8194, 64.0])
def test_bad_widths_are_refused(width):
    with pytest.raises(ValueError, match="expected an even integer in 16…8192"):
        studio_environment(width)


def test_the_directions_follow_threes_equirect_uv():
    d = texel_directions(4, 8)
    assert np.allclose(np.linalg.norm(d, axis=-1), 1)
    # Row 0 is near +y, the last row near −y; θ = π (r + ½) / H, φ = 2π (c + ½) / W − π.
    theta, phi = np.pi * 0.5 / 4, 2 * np.pi * 2.5 / 8 - np.pi
    assert np.allclose(
        d[0, 2], [np.cos(phi) * np.sin(theta), np.cos(theta), np.sin(phi) * np.sin(theta)]
    )
    # three's equirectUv: u = atan2(z, x) / 2π + ½, v = asin(y) / π + ½; row 0 is v = 1 − ½/H.
    u = np.arctan2(d[..., 2], d[..., 0]) / (2 * np.pi) + 0.5
    v = np.arcsin(d[..., 1]) / np.pi + 0.5
    assert np.allclose(u, (np.arange(8) + 0.5)[None, :] / 8)
    assert np.allclose(v, 1 - (np.arange(4) + 0.5)[:, None] / 4)
    assert solid_angles(4, 8).sum() * 8 == pytest.approx(4 * np.pi)


def test_the_integral_of_luminance_is_pi_and_a_white_lambertian_is_mid_grey_to_white(studio):
    assert luminance_integral(studio) == pytest.approx(np.pi, rel=1e-6)
    h, w, _ = studio.shape
    y = studio.astype(np.float64) @ LUMINANCE
    dirs, omega = texel_directions(h, w), solid_angles(h, w)
    # Radiance reflected by a white Lambertian facing up: E / π, E = ∫ L cos θ dω.
    facing_up = float((y * np.maximum(dirs[..., 1], 0) * omega).sum()) / np.pi
    assert 0.4 < facing_up < 0.7
    facing_front = float((y * np.maximum(dirs[..., 2], 0) * omega).sum()) / np.pi
    assert 0.18 < facing_front < 0.5


def test_brighter_above_the_floor_darker_and_the_lights_where_they_belong(studio):
    h, w, _ = studio.shape
    y = studio.astype(np.float64) @ LUMINANCE
    assert y[: h // 2].mean() > 5 * y[h // 2 :].mean()
    dirs = texel_directions(h, w)
    floor = y[dirs[..., 1] < -0.5]
    assert floor.std() < 1e-3 * floor.mean()  # the floor is plain grey
    walls = y[(dirs[..., 1] > 0.2) & (dirs[..., 1] < 0.25)]
    assert 0.15 < floor.mean() / np.median(walls) < 0.5
    # The key (front-left-up: −x, +y, +z) is the brightest; the fill (right, +x) is weaker; the
    # rim is behind (−z).
    brightest = dirs.reshape(-1, 3)[np.argmax(y)]
    assert brightest[0] < 0 and brightest[1] > 0 and brightest[2] > 0
    right = y[(dirs[..., 0] > 0.7) & (np.abs(dirs[..., 1]) < 0.3)].max()
    left = y[(dirs[..., 0] < -0.5) & (dirs[..., 1] > 0.3)].max()
    behind = y[(dirs[..., 2] < -0.8) & (dirs[..., 1] > 0.2)].max()
    assert left > 2 * right and behind > 2 * right > 4 * floor.mean()
    assert y[0].mean() > y[h // 2].mean()  # the overhead softbox


def test_smooth_edges_and_a_continuous_horizon_and_seam(studio):
    y = studio.astype(np.float64) @ LUMINANCE
    # No softbox edge steps by more than a tenth of the brightest light from one texel to the
    # next (its softness spans at least 10 texels at 1024 wide).
    assert np.abs(np.diff(y, axis=0)).max() < 0.1 * y.max()
    assert np.abs(np.diff(y, axis=1)).max() < 0.1 * y.max()
    h = y.shape[0]
    assert np.abs(y[h // 2] - y[h // 2 - 1]).max() < 0.01 * y.max()  # across the horizon
    assert np.abs(y[:, 0] - y[:, -1]).max() < 0.01 * y.max()  # across φ = ±π
    # Neutral: the dome and fills are grey, the key only slightly warm.
    assert (studio[..., 2] / studio[..., 0]).min() > 0.85


@pytest.mark.parametrize(("suffix", "bound"), [(".hdr", 2**-7), (".exr", 2**-11)])
def test_written_and_read_back_within_rgbe_or_half_precision(tmp_path, studio, suffix, bound):
    path = tmp_path / f"studio{suffix}"
    write_environment(path, studio)
    back = read_environment(path)
    assert back.shape == studio.shape and back.dtype == np.float32
    # RGBE: each texel's channels share the exponent of its largest (8-bit mantissas); half: 11
    # bits of each value.
    scale = studio.max(axis=-1, keepdims=True) if suffix == ".hdr" else studio
    assert (np.abs(back - studio) <= bound * scale).all()
    if suffix == ".hdr":
        assert luminance_integral(back) == pytest.approx(np.pi, rel=2**-7)
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temporary left


def test_a_bad_extension_is_refused_and_nothing_is_written(tmp_path, studio):
    for name in ("studio.png", "studio"):
        with pytest.raises(SPMMError, match=rf"{name}: an environment is written as \.hdr"):
            write_environment(tmp_path / name, studio)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("array", "message"),
    [
        (np.zeros((4, 8)), r"is \(height, width, 3\) RGB, not \(4, 8\)"),
        (np.zeros((4, 8, 3), np.int32), "dtype int32; expected floats"),
        (np.where(np.arange(96).reshape(4, 8, 3) == 41, np.nan, 1.0),
         r"texel \(column 5, row 1\) channel B is nan"),
        (np.full((4, 8, 3), -1.0), r"texel \(column 0, row 0\) channel R is -1.0"),
    ],
)  # fmt: skip
def test_bad_arrays_are_refused_naming_the_texel(tmp_path, array, message):
    with pytest.raises(SPMMError, match=message):
        write_environment(tmp_path / "bad.exr", array)
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_no_temporary_and_keeps_the_old_file(tmp_path, studio, monkeypatch):
    path = tmp_path / "studio.exr"
    path.write_bytes(b"old")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("spmm.io.environment_io.write_encoded", fail)
    with pytest.raises(SPMMError, match=r"studio\.exr: could not write"):
        write_environment(path, studio)
    assert [p.name for p in tmp_path.iterdir()] == ["studio.exr"] and path.read_bytes() == b"old"


def test_the_command_refuses_an_existing_file_without_force(tmp_path, capsys):
    out = tmp_path / "studio.hdr"
    assert main(["environment", "studio", str(out), "--width", "64"]) == 0
    first = out.read_bytes()
    assert "64 × 32 studio environment, ∫ Y dω = 3.1416" in capsys.readouterr().out
    assert main(["environment", "studio", str(out), "--width", "128"]) == 1
    assert "already exists (a file); --force replaces it" in capsys.readouterr().err
    assert out.read_bytes() == first
    assert main(["environment", "studio", str(out), "--width", "128", "--force"]) == 0
    assert read_environment(out).shape == (64, 128, 3)
    assert sorted(os.listdir(tmp_path)) == ["studio.hdr"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["x.png"], "x.png: an environment is written as .hdr"),
        (["x.hdr", "--width", "17"], "--width: 17; expected an even number in 16…8192"),
        (["x.hdr", "--width", "8"], "--width: 8; expected an even number"),
    ],
)
def test_the_command_refuses_bad_arguments_and_writes_nothing(
    tmp_path, capsys, monkeypatch, argv, message
):
    monkeypatch.chdir(tmp_path)
    assert main(["environment", "studio", *argv]) == 1
    assert message in capsys.readouterr().err
    assert os.listdir(tmp_path) == []


def test_the_command_has_help(capsys):
    with pytest.raises(SystemExit) as e:
        main(["environment", "studio", "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "usage: spmm environment studio" in out and "--force" in out


def test_it_rebuilds_the_committed_studio_hdr_byte_for_byte(tmp_path):
    out = tmp_path / "studio.hdr"
    assert main(["environment", "studio", str(out)]) == 0
    assert out.read_bytes() == COMMITTED.read_bytes()
    assert COMMITTED.stat().st_size < 2.5e6
