"""The catalogue file of `spmm fit-catalogue` (issue 18; docs/fit.md, "A catalogue"), read and
checked field by field before any work, and each material's content hash (what resuming skips
by).

    {"version": 1,
     "materials": [
       {"id": "denim", "input": "btfs/denim.btf", "fit": {"clusters": 8}, "pack": {"zstd": true}},
       {"id": "weave", "input": {"synth": "tiny-weave", "size": 16}}]}

`input` is a BTF path (relative to the catalogue's folder) or a `spmm synth` spec; `fit` and
`pack` hold the options of `spmm fit` and `spmm pack` by their long names (dashes or
underscores), checked against those commands' own parsers, so the two cannot drift apart.
"""

import argparse
import hashlib
import json
import re
from dataclasses import dataclass
from pathlib import Path

from spmm import __version__
from spmm.errors import SPMMError

FORMAT_VERSION = 1
HASH_FILE = ".catalogue-hash"  # in OUT_DIR/<id>/: the hash the material was built from
ID_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")
# Options the catalogue sets itself (paths, names, output policy) or that do not apply to a task.
NOT_OPTIONS = {
    "synth": {"preset", "out", "layout", "image_format", "zip", "per_view_folders", "separator"}
    | {"color_model", "components", "scalar", "model", "save_model", "quiet", "force"},
    "fit": {"input", "out", "report", "quiet", "force", "workers"},
    "pack": {"model", "out", "name", "force"},
}
WHY_NOT = {
    "workers": "each material is one task; `spmm fit-catalogue --workers` sets the parallelism",
    "name": "the packed material is named after its id",
}


@dataclass(frozen=True)
class Material:
    """One checked catalogue entry: its id, its input (an absolute path, or the argv of `spmm
    synth` after PRESET OUT), the argv of `spmm fit` and `spmm pack` after their paths, and
    the normalised description its hash is made of (every option, defaults included)."""

    id: str
    input_path: str | None
    synth_argv: tuple
    fit_argv: tuple
    pack_argv: tuple
    description: dict


def _parser(command):
    from spmm.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[command]


def _options(command):
    """{dest: argparse action} of a command's options a catalogue may set."""
    return {
        a.dest: a
        for a in _parser(command)._actions
        if a.option_strings and a.dest != "help" and a.dest not in NOT_OPTIONS[command]
    }


def _kind(action):
    if isinstance(action, argparse._StoreTrueAction):
        return "flag"
    if action.nargs not in (None, "?"):
        return "pair"
    return {int: "integer", float: "number"}.get(action.type, "string")


def _check_value(field, action, value):
    """The argv words for one option, or SPMMError naming the field."""
    kind = _kind(action)
    flag = action.option_strings[-1]
    number = (int,) if kind == "integer" else (int, float)
    if kind == "flag":
        if not isinstance(value, bool):
            raise SPMMError(f"{field}: {json.dumps(value)} is not true or false")
        return [flag] if value else []
    values = value if kind == "pair" else [value]
    if kind == "pair" and (not isinstance(value, list) or len(value) != action.nargs):
        raise SPMMError(f"{field}: {json.dumps(value)} is not a list of {action.nargs} numbers")
    words = []
    for v in values:
        if kind in ("integer", "number", "pair"):
            if isinstance(v, bool) or not isinstance(v, number):
                wanted = "an integer" if kind == "integer" else "a number"
                raise SPMMError(f"{field}: {json.dumps(value)} is not {wanted}")
        elif not isinstance(v, str):
            raise SPMMError(f"{field}: {json.dumps(value)} is not a string")
        if action.choices is not None and v not in action.choices:
            known = ", ".join(str(c) for c in action.choices)
            raise SPMMError(f"{field}: {json.dumps(v)} is not one of {known}")
        words.append(repr(v) if isinstance(v, float) else str(v))
    return [flag, *words]


def _command_options(field, command, given, positional=()):
    """(argv after the positional words, {dest: value} with every default) of a command's
    options in a catalogue object, refused field by field."""
    if not isinstance(given, dict):
        raise SPMMError(
            f"{field}: {json.dumps(given)} is not an object of `spmm {command}` options"
        )
    actions = _options(command)
    argv = []
    for key, value in given.items():
        dest = key.replace("-", "_")
        if dest not in actions:
            why = WHY_NOT.get(dest)
            if why:
                raise SPMMError(f"{field}.{key}: not allowed in a catalogue ({why})")
            known = ", ".join(sorted(d.replace("_", "-") for d in actions))
            raise SPMMError(f"{field}.{key}: not an option of `spmm {command}`; known: {known}")
        argv += _check_value(f"{field}.{key}", actions[dest], value)
    parser = _parser(command)
    try:
        parsed = parser.parse_args([*positional, *argv])
    except SystemExit:  # argparse printed why; name the field as well
        raise SPMMError(f"{field}: refused by `spmm {command}` (see above)") from None
    normalised = {d: getattr(parsed, d) for d in sorted(actions)}
    return tuple(argv), normalised


def file_digest(path):
    """sha256 of a file's bytes, or of a folder's files (relative names and bytes, sorted)."""
    path = Path(path)
    digest = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for p in files:
        if path.is_dir():
            digest.update(p.relative_to(path).as_posix().encode() + b"\0")
        with open(p, "rb") as f:
            while block := f.read(1 << 20):
                digest.update(block)
    return digest.hexdigest()


def _material(field, entry, base, seen):
    if not isinstance(entry, dict):
        raise SPMMError(f"{field}: {json.dumps(entry)} is not an object")
    unknown = sorted(set(entry) - {"id", "input", "fit", "pack"})
    if unknown:
        raise SPMMError(f"{field}.{unknown[0]}: unknown field; known: id, input, fit, pack")
    for key in ("id", "input"):
        if key not in entry:
            raise SPMMError(f"{field}.{key}: missing")
    mid = entry["id"]
    if not isinstance(mid, str) or not ID_PATTERN.fullmatch(mid):
        raise SPMMError(
            f"{field}.id: {json.dumps(mid)} must be 1–64 letters, digits, '.', '_' or '-', "
            "starting with a letter or digit (it names the output folder)"
        )
    if mid in seen:
        raise SPMMError(f"{field}.id: {json.dumps(mid)} is also the id of materials[{seen[mid]}]")
    source = entry["input"]
    input_path, synth_argv = None, ()
    if isinstance(source, str):
        path = (base / source).resolve()
        if not path.exists():
            raise SPMMError(f"{field}.input: {source}: no such file or folder (from {base})")
        input_path, described = str(path), {"sha256": None}
    elif isinstance(source, dict):
        spec = dict(source)
        preset = spec.pop("synth", None)
        presets = next(a for a in _parser("synth")._actions if a.dest == "preset").choices
        if preset not in presets:
            raise SPMMError(
                f"{field}.input.synth: {json.dumps(preset)} is not a preset; known: "
                f"{', '.join(presets)}"
            )
        if preset == "spmm-model":
            raise SPMMError(
                f"{field}.input.synth: spmm-model needs a model file; not in a catalogue"
            )
        synth_argv, options = _command_options(f"{field}.input", "synth", spec, [preset, "x"])
        synth_argv = (preset, *synth_argv)
        described = {"synth": preset, **options}
    else:
        raise SPMMError(f"{field}.input: {json.dumps(source)} is not a path or a synth object")
    fit_argv, fit = _command_options(f"{field}.fit", "fit", entry.get("fit", {}), ["i", "o"])
    pack_argv, pack = _command_options(f"{field}.pack", "pack", entry.get("pack", {}), ["m", "o"])
    description = {"id": mid, "input": described, "fit": fit, "pack": pack}
    return Material(mid, input_path, synth_argv, fit_argv, pack_argv, description)


def load_catalogue(path):
    """[Material] of a catalogue file, every field checked (SPMMError naming the file and the
    field, e.g. `cat.json: materials[1].fit.clusters: "8" is not an integer`)."""
    path = Path(path)
    try:
        document = json.loads(path.read_text("utf-8"))
    except OSError as e:
        raise SPMMError(f"{path}: {e.strerror or e}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise SPMMError(f"{path}: not JSON ({e})") from None
    try:
        if not isinstance(document, dict):
            raise SPMMError("(root): not an object with a materials list")
        unknown = sorted(set(document) - {"version", "materials"})
        if unknown:
            raise SPMMError(f"{unknown[0]}: unknown field; known: version, materials")
        version = document.get("version", FORMAT_VERSION)
        if version != FORMAT_VERSION:
            raise SPMMError(f"version: {json.dumps(version)}; this tool reads {FORMAT_VERSION}")
        entries = document.get("materials")
        if not isinstance(entries, list) or not entries:
            raise SPMMError("materials: missing or not a non-empty list")
        seen, out = {}, []
        for i, entry in enumerate(entries):
            material = _material(f"materials[{i}]", entry, path.parent.resolve(), seen)
            seen[material.id] = i
            out.append(material)
    except SPMMError as e:
        raise SPMMError(f"{path}: {e}") from None
    return out


def material_hash(material):
    """sha256 (hex) of what a built material depends on: its input's bytes (or synth spec),
    every fit and pack option (defaults included), the catalogue format and the tool version."""
    description = dict(material.description)
    if material.input_path is not None:
        description["input"] = {"sha256": file_digest(material.input_path)}
    text = json.dumps(
        {"catalogue": FORMAT_VERSION, "tool": __version__, **description},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()


def recorded_hash(folder):
    """The hash recorded in a built material's folder, or None (not built by fit-catalogue, or
    not finished)."""
    try:
        record = json.loads((Path(folder) / HASH_FILE).read_text("utf-8"))
    except (OSError, ValueError):
        return None
    if not (Path(folder) / "manifest.json").is_file() or not isinstance(record, dict):
        return None
    return record.get("hash")
