"""`spmm fit-catalogue` (issue 18): materials as Dask tasks, a lost worker's task run again,
the bytes of a local run, resumed by hash, a bad field refused before any work."""

import json
import os
import threading
import time

import pytest

from spmm.cli import main

distributed = pytest.importorskip("distributed")

# Tiny materials (seconds each): 4 × 4 texels, few atoms, no refinement, no pyramid.
FIT = {"clusters": 2, "max-lobes": 1, "lpca": 1, "levels": 1, "parallax": "off"}
FIT |= {"no-refine": True, "families": "lambertian,blinn_phong"}


def _catalogue(folder, materials=None):
    materials = materials or [
        {"id": f"weave-{seed}", "input": {"synth": "tiny-weave", "size": 4, "seed": seed}}
        for seed in (1, 2, 3)
    ]
    path = folder / "catalogue.json"
    path.write_text(json.dumps({"version": 1, "materials": [{**m, "fit": FIT} for m in materials]}))
    return path


def _files(folder):
    """{relative path: bytes} of the built materials (the run's report holds timings)."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != "catalogue-report.json"
    }


async def _exit_now():
    """Ends a Dask worker's process on the spot (run on it; async, so run() need not wait)."""
    os._exit(1)


def _kill_a_busy_worker_after_the_first_material(client, out, killed, stop):
    """When the first material is in place, end (os._exit) a worker that is building another."""
    while not stop.is_set() and not any(out.glob("*/manifest.json")):
        time.sleep(0.05)
    while not stop.is_set():
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            killed.append(busy[0])
            client.run(_exit_now, workers=[busy[0]], wait=False)
            return
        time.sleep(0.05)


def test_a_catalogue_survives_a_lost_worker_with_the_bytes_of_a_local_run(tmp_path, capsys):
    catalogue = _catalogue(tmp_path)
    local, remote = tmp_path / "local", tmp_path / "dask"
    assert main(["fit-catalogue", str(catalogue), str(local), "--in-process", "--quiet"]) == 0
    expected = _files(local)
    ids = {name.split("/")[0] for name in expected}
    assert ids == {"weave-1", "weave-2", "weave-3"}
    assert all(f"{i}/manifest.json" in expected and f"{i}/.catalogue-hash" in expected for i in ids)

    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        status, killed, stop = [], [], threading.Event()
        command = ["fit-catalogue", str(catalogue), str(remote), "--quiet"]
        command += ["--scheduler", cluster.scheduler_address]
        runner = threading.Thread(target=lambda: status.append(main(command)))
        runner.start()
        _kill_a_busy_worker_after_the_first_material(client, remote, killed, stop)
        runner.join(timeout=180)
        stop.set()
        assert not runner.is_alive(), "fit-catalogue did not finish"
        assert killed, "no worker was busy when the first material was done"
        assert status == [0], capsys.readouterr().err
        assert "3 done, 0 skipped" in capsys.readouterr().out
        assert _files(remote) == expected  # every material, byte for byte
        assert not [p for p in remote.iterdir() if p.name.startswith(".")]  # no scratch left

        # A second run skips all three by hash, and touches nothing.
        times = {p: p.stat().st_mtime_ns for p in remote.rglob("*") if p.is_file()}
        times.pop(remote / "catalogue-report.json")
        assert main(command) == 0
        assert "0 done, 3 skipped" in capsys.readouterr().out
        assert {p: p.stat().st_mtime_ns for p in times} == times


def test_a_changed_option_rebuilds_only_that_material(tmp_path, capsys):
    materials = [
        {"id": "a", "input": {"synth": "tiny-weave", "size": 4, "seed": 1}},
        {"id": "b", "input": {"synth": "tiny-weave", "size": 4, "seed": 2}},
    ]
    out = tmp_path / "out"
    command = ["fit-catalogue", str(_catalogue(tmp_path, materials)), str(out)]
    command += ["--in-process", "--quiet"]
    assert main(command) == 0
    materials[1]["input"]["seed"] = 3
    assert main(["fit-catalogue", str(_catalogue(tmp_path, materials)), *command[2:]]) == 0
    assert "1 done, 1 skipped" in capsys.readouterr().out.splitlines()[-3]
    report = json.loads((out / "catalogue-report.json").read_text())
    statuses = [(m["id"], m["status"]) for m in report["materials"]]
    assert statuses == [("a", "skipped"), ("b", "done")]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"fit": {"clusters": "eight"}}, 'materials[1].fit.clusters: "eight" is not an integer'),
        ({"fit": {"cluster": 2}}, "materials[1].fit.cluster: not an option of `spmm fit`"),
        ({"fit": {"workers": 2}}, "materials[1].fit.workers: not allowed in a catalogue"),
        ({"pack": {"quality": "best"}}, 'materials[1].pack.quality: "best" is not one of full'),
        ({"input": "missing.btf"}, "materials[1].input: missing.btf: no such file or folder"),
        ({"input": {"synth": "velvet"}}, 'materials[1].input.synth: "velvet" is not a preset'),
        ({"id": "weave-1"}, 'materials[1].id: "weave-1" is also the id of materials[0]'),
        ({"id": "../up"}, 'materials[1].id: "../up" must be 1–64 letters'),
        ({"colour": "red"}, "materials[1].colour: unknown field"),
    ],
)
def test_a_bad_field_is_refused_by_name_before_any_work(tmp_path, capsys, change, message):
    good = {"id": "weave-1", "input": {"synth": "tiny-weave", "size": 4}}
    bad = {"id": "weave-2", "input": {"synth": "tiny-weave", "size": 4}, **change}
    path = tmp_path / "catalogue.json"
    path.write_text(json.dumps({"materials": [good, bad]}))
    out = tmp_path / "out"
    assert main(["fit-catalogue", str(path), str(out), "--quiet"]) == 1
    assert f"spmm fit-catalogue: error: {path}: {message}" in capsys.readouterr().err
    assert not out.exists()


def test_the_help_documents_every_option(capsys):
    with pytest.raises(SystemExit) as e:
        main(["fit-catalogue", "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    for option in ("--workers", "--scheduler", "--in-process", "--retries", "--quiet", "--force"):
        assert option in text
    assert "usage: spmm fit-catalogue" in text and "CATALOGUE.json" in text
