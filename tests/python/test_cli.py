import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from spmm.cli import main

REPO = Path(__file__).resolve().parents[2]
COMMANDS = ["synth", "info", "fit", "fit-catalogue", "report", "pack", "eval", "demo"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    assert e.value.code == 0
    assert f"usage: spmm {command}" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["synth", "info", "fit", "fit-catalogue", "pack", "demo"])
def test_every_writing_command_offers_force_and_the_readers_do_not(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    assert "--force" in capsys.readouterr().out
    for reader in ("report", "eval"):
        with pytest.raises(SystemExit):
            main([reader, "--help"])
        assert "--force" not in capsys.readouterr().out


def test_synth_fit_pack_eval_end_to_end(tmp_path, capsys):
    btf, model, out = tmp_path / "b.npz", tmp_path / "m.npz", tmp_path / "mat"
    assert main(["synth", "tiny-weave", str(btf), "--size", "6", "--seed", "2"]) == 0
    assert main(["fit", str(btf), str(model), "--clusters", "2", "--lpca", "1", "--quiet"]) == 0
    assert main(["pack", str(model), str(out), "--size-mm", "3", "3"]) == 0
    probes = tmp_path / "p.json"
    probes.write_text(
        json.dumps(
            {
                "probes": [
                    {"uv": [0.5, 0.5], "wi": [0, 0, 1], "wo": [0, 0, 1]},
                    {"uv": [0.1, 0.2], "wi": [0, 0, -1], "wo": [0, 0, 1]},
                ]
            }
        )
    )
    capsys.readouterr()
    assert main(["eval", str(out), str(probes)]) == 0
    values = np.array(json.loads(capsys.readouterr().out)["values"])
    assert values.shape == (2, 3) and np.all(values[0] > 0) and np.all(values[1] == 0)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["name"] == "mat" and manifest["physicalSize"] == {"widthMm": 3, "heightMm": 3}


def test_bad_input_exits_non_zero_naming_the_file_and_writes_nothing(tmp_path, capsys):
    missing = tmp_path / "nope.npz"
    assert main(["fit", str(missing), str(tmp_path / "m.npz")]) == 1
    assert f"spmm fit: error: {missing}: no such file" in capsys.readouterr().err
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    assert main(["pack", str(junk), str(tmp_path / "out")]) == 1
    assert "junk.npz: not a readable .npz archive" in capsys.readouterr().err
    assert main(["synth", "tiny-weave", str(tmp_path / "b.npz"), "--size", "0"]) == 1
    assert "--size: 0 texels is outside" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.npz"]


def test_the_console_script_runs_as_a_separate_process(tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "spmm", "--version"], capture_output=True, text=True, check=True
    )
    assert result.stdout.startswith("spmm-tools ")


def _has_avx512():
    """Whether numpy dispatches AVX-512 kernels on this CPU (its X86_V4 level)."""
    from numpy._core._multiarray_umath import __cpu_features__

    return bool(__cpu_features__.get("AVX512F"))


def test_the_committed_demo_material_is_what_spmm_demo_makes(tmp_path):
    """The viewer's built-in demo (public/) is reproducible: `spmm demo` regenerates it exactly.
    Only the smallest is rebuilt here (the others take minutes through the same code path).

    Two rebuilds on one machine are the same bytes, everywhere. The committed bytes depend on the
    kernels: they are numpy's AVX-512 paths with OpenBLAS's SkylakeX kernels. OpenBLAS picks its
    kernels by CPU, and on an AMD EPYC with AVX-512 it picks Haswell's, whose rounding moves the
    last digit of a triangle's inverse in directions.json and the fit's lobe choices (seen
    2026-12-25; OPENBLAS_CORETYPE=SkylakeX there gives the committed bytes, Zen does not). So
    where the CPU has AVX-512 the rebuilds run with OPENBLAS_CORETYPE=SkylakeX and are compared
    with the committed bytes; without AVX-512 (numpy's X86_V3: its own kernels round differently,
    seen on another AMD EPYC on 2026-12-24) that comparison is skipped, with the reason."""
    first, second = tmp_path / "a", tmp_path / "b"
    for out in (first, second):
        if _has_avx512():
            env = {**os.environ, "OPENBLAS_CORETYPE": "SkylakeX"}
            run = "import sys; from spmm.cli import main; sys.exit(main())"
            args = ["demo", str(out), "--only", "demo-weave"]
            subprocess.run([sys.executable, "-c", run, *args], env=env, check=True)
        else:
            assert main(["demo", str(out), "--only", "demo-weave"]) == 0
    committed = REPO / "public" / "materials" / "demo-weave"
    names = sorted(p.name for p in committed.iterdir())
    for out in (first, second):
        assert names == sorted(p.name for p in (out / "demo-weave").iterdir())
    for name in names:
        assert (first / "demo-weave" / name).read_bytes() == (
            second / "demo-weave" / name
        ).read_bytes(), f"{name}: two rebuilds differ"
    if not _has_avx512():
        pytest.skip(
            "the committed demo's bytes are compared only where numpy has AVX-512: without it "
            "the fit rounds differently (two rebuilds here agree byte for byte)"
        )
    for name in names:
        assert (committed / name).read_bytes() == (first / "demo-weave" / name).read_bytes(), name
