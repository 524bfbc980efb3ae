"""`spmm environment lights MAP` (issue 15): the median-cut lights of an environment on the
command line, with the sampler's check and a JSON copy written atomically; bad maps named."""

import json

import pytest

from spmm.cli import main
from spmm.core.median_cut import map_integral
from spmm.io.environment_io import read_environment

STUDIO = "src/environment/studio.hdr"


def test_lights_of_the_studio_sum_to_its_integral_and_the_sampler_agrees(tmp_path, capsys):
    out = tmp_path / "lights.json"
    assert (
        main(
            [
                "environment",
                "lights",
                STUDIO,
                "--lights",
                "4",
                "--json",
                str(out),
                "--check-sampling",
                "64",
            ]
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "4 median-cut lights" in text and "largest relative error" in text
    document = json.loads(out.read_text())
    assert [document["width"], document["height"]] == [1024, 512]
    colours = [light["color"] for light in document["lights"]]
    integral = map_integral(read_environment(STUDIO))
    for c in range(3):
        assert sum(col[c] for col in colours) == pytest.approx(integral[c], rel=1e-9)
    error = float(text.rsplit("largest relative error ", 1)[1].split()[0])
    assert error < 1e-2
    assert not [p for p in tmp_path.iterdir() if p.name != "lights.json"]  # no temporary left


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--lights", "0"], "--lights: 0"),
        (["--lights", "65"], "--lights: 65"),
        (["--check-sampling", "-1"], "--check-sampling: -1"),
    ],
)
def test_bad_arguments_are_named(args, message, capsys):
    assert main(["environment", "lights", STUDIO, *args]) != 0
    assert message in capsys.readouterr().err


def test_a_map_with_nan_is_refused_by_name(capsys):
    bad = "tests/e2e/fixtures/environments/nan.exr"
    assert main(["environment", "lights", bad]) != 0
    err = capsys.readouterr().err
    assert "nan.exr" in err and "NaN" in err
