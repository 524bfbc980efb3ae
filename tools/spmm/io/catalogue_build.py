"""One catalogue material, built: synth (or read) → fit → pack into OUT_DIR/<id>/ (issue 18).

Everything is written in a scratch folder inside OUT_DIR (`.<id>.<random>.catalogue-tmp`, on
the output's file system), the packed folder gets its `.catalogue-hash`, and only then is it
renamed to OUT_DIR/<id> in one step: a run stopped at any point, a worker killed included,
leaves either the old material or the new one, never a half-packed one. The scratch folders
of a killed worker are removed by the next run (remove_scratch).
"""

import contextlib
import io
import json
import re
import shutil
import tempfile
import time
from pathlib import Path

from spmm.errors import SPMMError
from spmm.io.atomic import move_into_place
from spmm.io.catalogue import HASH_FILE

SCRATCH_SUFFIX = ".catalogue-tmp"
STAGES = ("input", "fit", "pack")  # what each material's progress bar counts
EVENT_TOPIC = "spmm-fit-catalogue"  # the Dask event topic of the stage messages


def _spmm(argv):
    """Run one `spmm` command in this process, its printed lines captured (returned), its
    errors raised as SPMMError (not printed): the caller reports them per material."""
    from spmm.cli import build_parser

    args = build_parser().parse_args([str(a) for a in argv])
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        args.run(args)
    return printed.getvalue()


def build_material(material, digest, out_dir, on_stage=None):
    """Build one material (spmm.io.catalogue.Material) into out_dir/<id>; returns
    {"id", "status": "done", "seconds", "stages_s"}. on_stage(name) is called as each stage
    of STAGES starts, and with "done". Errors of the input (SPMMError) propagate, naming the
    material."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    stages = {}
    scratch = Path(tempfile.mkdtemp(prefix=f".{material.id}.", suffix=SCRATCH_SUFFIX, dir=out_dir))
    try:

        def stage(name, argv):
            if on_stage:
                on_stage(name)
            began = time.perf_counter()
            _spmm(argv)
            stages[name] = round(time.perf_counter() - began, 3)

        btf = material.input_path
        if btf is None:
            btf = scratch / "btf.npz"
            preset, *options = material.synth_argv
            stage("input", ["synth", preset, btf, *options, "--quiet"])
        elif on_stage:
            on_stage("input")
        model, packed = scratch / "model.npz", scratch / material.id
        stage("fit", ["fit", btf, model, *material.fit_argv, "--quiet"])
        stage("pack", ["pack", model, packed, "--name", material.id, *material.pack_argv])
        record = {"hash": digest, "material": material.description}
        (packed / HASH_FILE).write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
        move_into_place(packed, out_dir / material.id)
    except SPMMError as e:
        raise SPMMError(f"{material.id}: {e}") from None
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if on_stage:
        on_stage("done")
    seconds = round(time.perf_counter() - start, 3)
    return {"id": material.id, "status": "done", "seconds": seconds, "stages_s": stages}


def build_on_worker(material, digest, out_dir, run_id):
    """build_material as a Dask task: stage messages go to the scheduler's event log (topic
    EVENT_TOPIC, tagged with the run's id), which the client turns into progress bars. An
    SPMMError (bad input: the same on every try) is returned as a failure instead of raised,
    so that Dask's retries are spent only on what may pass on another try (a lost worker, a
    full disk, memory)."""
    from distributed import get_worker

    worker = get_worker()

    def on_stage(name):
        worker.log_event(EVENT_TOPIC, {"run": run_id, "id": material.id, "stage": name})

    try:
        return build_material(material, digest, out_dir, on_stage)
    except SPMMError as e:
        return {"id": material.id, "status": "failed", "reason": str(e)}


def remove_scratch(out_dir, ids):
    """Remove scratch folders that a stopped run or a killed worker left for these ids."""
    # mkdtemp's names: the prefix, 8 of [a-z0-9_], the suffix (ids may hold dots: "a" must not
    # match the scratch of "a.b")
    names = re.compile(
        "|".join(re.escape(f".{i}.") + "[a-z0-9_]{8}" + re.escape(SCRATCH_SUFFIX) for i in ids)
    )
    if not ids or not Path(out_dir).is_dir():
        return
    for leftover in Path(out_dir).iterdir():
        if leftover.is_dir() and names.fullmatch(leftover.name):
            shutil.rmtree(leftover, ignore_errors=True)
