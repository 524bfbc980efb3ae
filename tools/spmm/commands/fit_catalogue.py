"""`spmm fit-catalogue CATALOGUE.json OUT_DIR`: fit and pack many materials as Dask tasks."""

import json
import os
import sys
import time
import uuid
from pathlib import Path

from spmm.errors import SPMMError


def add_parser(sub):
    p = sub.add_parser(
        "fit-catalogue",
        help="fit and pack every material of a catalogue as tasks on Dask distributed",
        description="Fit and pack every material of CATALOGUE.json (docs/fit.md, 'A catalogue'; "
        "issue 18) into OUT_DIR/<id>/, one Dask task a material, on a local cluster of "
        "--workers processes or on a running scheduler (--scheduler). Resumable: a material "
        "whose OUT_DIR/<id>/.catalogue-hash matches the hash of its input bytes (or synth "
        "spec), its fit and pack options and the tool version is skipped. Each material is "
        "written in a scratch folder and renamed into place, so a stopped run leaves no "
        "half-packed material. The tasks of a lost worker are run again (Dask reschedules "
        "them; --retries for errors raised in a task). One progress bar a material on "
        "stderr, its stage (input, fit, pack) as its text; a summary (done, skipped, failed "
        "with reasons) at the end and in OUT_DIR/catalogue-report.json. Exit status 1 when "
        "any material failed.",
    )
    p.add_argument("catalogue", help="catalogue file (.json; docs/fit.md for the format)")
    p.add_argument("out_dir", help="output folder: one packed material folder per id")
    p.add_argument(
        "--workers",
        type=int,
        default=os.cpu_count() or 1,
        help="worker processes of the local Dask cluster, one thread and one material each, "
        "each allowed the machine's memory / N (default: the machine's cores, "
        f"{os.cpu_count() or 1} here); ignored with --scheduler",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a running Dask scheduler (e.g. tcp://10.0.0.5:8786) instead of a local "
        "cluster; its workers need spmm-tools installed and must see the inputs and OUT_DIR "
        "at the same paths (a shared file system)",
    )
    p.add_argument(
        "--in-process",
        action="store_true",
        help="no Dask: build the materials one after another in this process (the same bytes)",
    )
    p.add_argument(
        "--retries",
        type=int,
        default=2,
        help="times Dask runs again a task that raised (a full disk, memory; default 2); bad "
        "input fails at once, and the tasks of a lost worker are rescheduled regardless "
        "(distributed.scheduler.allowed-failures)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.add_argument(
        "--force",
        action="store_true",
        help="replace OUT_DIR/<id> folders that fit-catalogue did not write (no .catalogue-hash); "
        "folders it wrote are replaced when their hash differs, without --force",
    )
    p.set_defaults(run=run)


class _Bars:
    """One tqdm bar a material on stderr: input, fit, pack, with the stage as its text."""

    def __init__(self, ids, enabled):
        from tqdm import tqdm

        from spmm.io.catalogue_build import STAGES

        self.stages = STAGES
        self.bars = {}
        width = max((len(i) for i in ids), default=0)
        for position, material_id in enumerate(ids):
            self.bars[material_id] = tqdm(
                total=len(STAGES),
                desc=material_id.ljust(width),
                unit="stage",
                position=position,
                leave=False,
                disable=not enabled,
                dynamic_ncols=True,
                postfix="queued",
            )

    def stage(self, material_id, name):
        bar = self.bars[material_id]
        done = len(self.stages) if name == "done" else self.stages.index(name)
        bar.update(max(0, done - bar.n))
        bar.set_postfix_str(name)

    def failed(self, material_id):
        self.bars[material_id].set_postfix_str("failed")

    def close(self):
        for bar in self.bars.values():
            bar.close()


def _plan(args, materials):
    """(to build: [(material, hash)], skipped: [summary entries]), refusing before any work an
    OUT_DIR/<id> that fit-catalogue did not write (unless --force) or that holds an input."""
    from spmm.io.catalogue import HASH_FILE, material_hash, recorded_hash
    from spmm.io.output_policy import check_outputs

    out = Path(args.out_dir)
    if out.exists() and not out.is_dir():
        raise SPMMError(f"{out}: is a file; OUT_DIR must be a folder")
    folders = [out / m.id for m in materials]
    check_outputs(folders, inputs=[m.input_path for m in materials], force=True)
    todo, skipped = [], []
    for material, folder in zip(materials, folders, strict=True):
        digest = material_hash(material)
        recorded = recorded_hash(folder)
        if recorded == digest:
            skipped.append({"id": material.id, "status": "skipped", "hash": digest})
            continue
        if folder.exists() and recorded is None and not args.force:
            raise SPMMError(
                f"{folder}: exists and has no {HASH_FILE} (not written by fit-catalogue, or "
                "unfinished); --force replaces it"
            )
        todo.append((material, digest))
    return todo, skipped


def _in_process(todo, out_dir, bars):
    from spmm.io.catalogue_build import build_material

    results = []
    for material, digest in todo:
        try:
            result = build_material(
                material, digest, out_dir, lambda s, i=material.id: bars.stage(i, s)
            )
        except (SPMMError, OSError, MemoryError) as e:
            result = {"id": material.id, "status": "failed", "reason": str(e) or repr(e)}
        results.append({**result, "hash": digest})
        if result["status"] == "failed":
            bars.failed(material.id)
    return results


def _client(args):
    """(Dask client, local cluster or None)."""
    import logging

    from distributed import Client, LocalCluster

    if args.scheduler:
        try:
            return Client(args.scheduler, timeout="30s"), None
        except (OSError, TimeoutError) as e:
            raise SPMMError(f"--scheduler: cannot reach {args.scheduler} ({e})") from None
    cluster = LocalCluster(
        n_workers=args.workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster


def _on_dask(args, todo, out_dir, bars):
    """Submit one task a material and follow them: stage events into the bars, results and
    failures (a KilledWorker after too many lost workers included) into the summary."""
    from spmm.io.catalogue_build import EVENT_TOPIC, build_on_worker

    client, cluster = _client(args)
    run_id = uuid.uuid4().hex[:12]  # this run's tasks and events, on a shared scheduler
    try:
        futures = {
            client.submit(
                build_on_worker,
                material,
                digest,
                str(out_dir),
                run_id,
                key=f"spmm-material-{material.id}-{run_id}",
                retries=args.retries,
            ): (material, digest)
            for material, digest in todo
        }
        results, applied, pending = {}, set(), dict(futures)
        while pending:
            time.sleep(0.2)
            for _, message in client.get_events(EVENT_TOPIC):
                key = (message.get("run"), message.get("id"), message.get("stage"))
                if key[0] == run_id and key not in applied:
                    applied.add(key)
                    bars.stage(key[1], key[2])
            for future in [f for f in pending if f.done()]:
                material, digest = pending.pop(future)
                if future.status == "finished":
                    result = future.result()
                else:
                    error = future.exception()
                    reason = f"{type(error).__name__}: {error}"
                    result = {"id": material.id, "status": "failed", "reason": reason}
                if result["status"] == "failed":
                    bars.failed(material.id)
                else:
                    bars.stage(material.id, "done")
                results[material.id] = {**result, "hash": digest}
        return [results[m.id] for m, _ in todo]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _summary(entries, elapsed):
    counts = {s: sum(e["status"] == s for e in entries) for s in ("done", "skipped", "failed")}
    lines = [
        f"fit-catalogue: {len(entries)} materials in {elapsed:.1f} s: {counts['done']} done, "
        f"{counts['skipped']} skipped (hash matches), {counts['failed']} failed"
    ]
    for e in entries:
        detail = {
            "done": f"{e.get('seconds', 0):.1f} s",
            "skipped": "already built from the same input and options",
            "failed": e.get("reason", ""),
        }[e["status"]]
        lines.append(f"  {e['status']:<8} {e['id']}: {detail}")
    return counts, lines


def run(args):
    from spmm.io.atomic import atomic_file
    from spmm.io.catalogue import load_catalogue
    from spmm.io.catalogue_build import remove_scratch

    if args.workers < 1:
        raise SPMMError(f"--workers: {args.workers} must be at least 1")
    if args.retries < 0:
        raise SPMMError(f"--retries: {args.retries} must be 0 or more")
    start = time.perf_counter()
    materials = load_catalogue(args.catalogue)  # every field checked before any work
    todo, skipped = _plan(args, materials)
    out_dir = Path(args.out_dir).resolve()
    ids = [m.id for m in materials]
    remove_scratch(out_dir, ids)
    bars = _Bars([m.id for m, _ in todo], enabled=not args.quiet)
    try:
        if not todo:
            built = []
        elif args.in_process:
            built = _in_process(todo, out_dir, bars)
        else:
            built = _on_dask(args, todo, out_dir, bars)
    finally:
        bars.close()
        remove_scratch(out_dir, ids)
    by_id = {e["id"]: e for e in [*built, *skipped]}
    entries = [by_id[i] for i in ids]
    counts, lines = _summary(entries, time.perf_counter() - start)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = {"catalogue": str(Path(args.catalogue).resolve()), **counts, "materials": entries}
    with atomic_file(out_dir / "catalogue-report.json") as tmp:
        Path(tmp).write_text(json.dumps(report, indent=2) + "\n")
    print("\n".join(lines))
    sys.stdout.flush()
    if counts["failed"]:
        failed = ", ".join(e["id"] for e in entries if e["status"] == "failed")
        raise SPMMError(f"{counts['failed']} of {len(entries)} materials failed: {failed}")
