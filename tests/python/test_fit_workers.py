"""`spmm fit --workers N` (issue 18): the per-cluster stages in N processes, the same bytes as
one worker at one BLAS thread (each worker runs at one; spmm.core.parallel)."""

from threadpoolctl import threadpool_limits

from spmm.cli import main

# Small enough for seconds a fit, with what makes the bytes depend on the BLAS thread count:
# the continuous refinement, and a second pyramid level.
FIT = ["--clusters", "2", "--max-lobes", "2", "--lpca", "1", "--levels", "2"]
FIT += ["--parallax", "off", "--seed", "0", "--quiet"]


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*")}


def test_two_workers_pack_the_bytes_of_one(tmp_path, capsys):
    btf = tmp_path / "b.npz"
    assert main(["synth", "tiny-weave", str(btf), "--size", "8", "--seed", "2", "--quiet"]) == 0
    packed = {}
    for workers in (1, 2):
        model, out = tmp_path / f"m{workers}.npz", tmp_path / f"p{workers}"
        with threadpool_limits(1):  # the one worker as each of the two runs
            assert main(["fit", str(btf), str(model), *FIT, "--workers", str(workers)]) == 0
        assert main(["pack", str(model), str(out), "--name", "m"]) == 0
        packed[workers] = _files(out)
    assert sorted(packed[1]) == sorted(packed[2]) and "manifest.json" in packed[1]
    for name, data in packed[1].items():
        assert data == packed[2][name], f"{name}: --workers 2 differs from --workers 1"


def test_a_bad_worker_count_is_refused_by_name_before_any_work(tmp_path, capsys):
    btf = tmp_path / "b.npz"
    assert main(["synth", "tiny-weave", str(btf), "--size", "4", "--quiet"]) == 0
    assert main(["fit", str(btf), str(tmp_path / "m.npz"), "--workers", "0"]) == 1
    assert "spmm fit: error: --workers: 0 must be a whole number of at least 1" in (
        capsys.readouterr().err
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.npz"]
