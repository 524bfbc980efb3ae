"""Read a packed material folder back, checking it as the viewer's loader does."""

import hashlib
import json
from pathlib import Path

import numpy as np

from spmm.constants import MANIFEST_VERSION
from spmm.core.evaluate import EvaluationData
from spmm.core.packed_layout import LOBES_PER_ROW, TABLE_WIDTH, PackedLevel, PackedMaterial
from spmm.core.pyramid import atlas_rects
from spmm.core.spmm_model import FAMILY_NAMES
from spmm.errors import SPMMError
from spmm.io.directions_file import parse_directions
from spmm.io.ktx2 import decode_ktx2, describe_ktx2
from spmm.io.png16 import read_png16
from spmm.io.schema import validate

DTYPES = {
    "r16f": np.float16,
    "rg8ui": np.uint8,
    "rgba16ui": np.uint16,
    "rgba16f": np.float16,
    "rgb16f": np.float16,
}


def _read_manifest(folder):
    path = folder / "manifest.json"
    try:
        manifest = json.loads(path.read_text("utf-8"))
    except FileNotFoundError:
        raise SPMMError(f"{path}: no such file (is {folder} a packed material?)") from None
    except json.JSONDecodeError as e:
        raise SPMMError(f"{path}: not valid JSON ({e})") from None
    if isinstance(manifest, dict) and manifest.get("version") not in (None, MANIFEST_VERSION):
        raise SPMMError(
            f"{path}: manifest version {manifest.get('version')!r}; this tool reads version "
            f"{MANIFEST_VERSION} "
            "(re-pack the model with `spmm pack`)"
        )
    validate(manifest, "manifest", str(path))
    return manifest


def _read_files(folder, manifest):
    blobs = {}
    for entry in manifest["files"]:
        path = folder / entry["path"]
        try:
            blob = path.read_bytes()
        except FileNotFoundError:
            raise SPMMError(f"{path}: listed in the manifest but missing") from None
        if len(blob) != entry["bytes"]:
            raise SPMMError(f"{path}: {len(blob)} bytes, the manifest says {entry['bytes']}")
        if hashlib.sha256(blob).hexdigest() != entry["sha256"]:
            raise SPMMError(f"{path}: checksum does not match the manifest's sha256")
        blobs[entry["path"]] = blob
    return blobs


def _texture(folder, role, spec, blobs):
    path = folder / spec["file"]
    if spec["file"] not in blobs:
        raise SPMMError(
            f"{folder / 'manifest.json'}: texture {role} refers to {spec['file']}, "
            "which field files lacks"
        )
    if spec["container"] == "ktx2":
        info = describe_ktx2(blobs[spec["file"]], str(path))
        if info["format"] != spec["format"] or info["supercompression"] != spec["supercompression"]:
            raise SPMMError(
                f"{path}: a {info['format']} KTX2 ({info['supercompression']}), the manifest "
                f"says {spec['format']} ({spec['supercompression']})"
            )
        array = decode_ktx2(blobs[spec["file"]], str(path))
    else:
        array = read_png16(path, DTYPES[spec["format"]], spec["layers"])
    shape = (spec["height"], spec["width"])
    got = array.shape[-3:-1]
    layers = array.shape[0] if array.ndim == 4 else 0
    if got != shape or layers != spec["layers"]:
        raise SPMMError(
            f"{path}: a {got[1]}×{got[0]} texture with {layers} layers, the manifest says "
            f"{spec['width']}×{spec['height']} with {spec['layers']}"
        )
    return array


def load_packed(folder):
    """(EvaluationData of the packed values, manifest dict); every error names the file."""
    folder = Path(folder)
    manifest = _read_manifest(folder)
    blobs = _read_files(folder, manifest)
    tex = {role: _texture(folder, role, spec, blobs) for role, spec in manifest["textures"].items()}
    light_file, view_file = manifest["directions"]["light"], manifest["directions"]["view"]
    for file in (light_file, view_file):
        if file not in blobs:
            raise SPMMError(f"{folder / 'manifest.json'}: refers to {file}, absent from files")
    light_dirs, light_tri = parse_directions(blobs[light_file], str(folder / light_file))
    view_dirs, view_tri = parse_directions(blobs[view_file], str(folder / view_file))
    model = manifest["model"]
    c, k, j = manifest["clusters"], model["lpcaComponents"], model["lobeTableSize"]
    t = manifest["texels"]
    where = {role: folder / spec["file"] for role, spec in manifest["textures"].items()}

    def need(ok, role, what):
        if not ok:
            raise SPMMError(f"{where.get(role, folder)}: {what}")

    levels = _levels(folder / "manifest.json", manifest)
    atlas_h, atlas_w = tex["texels"].shape[:2]
    _, expected_atlas = atlas_rects(t["width"], t["height"], len(levels))
    need(
        (atlas_w, atlas_h) == expected_atlas and tex["texels"].shape[2] == 2,
        "texels",
        f"a {atlas_w}×{atlas_h} atlas; {len(levels)} level(s) of {t['width']}×{t['height']} "
        f"texels need {expected_atlas[0]}×{expected_atlas[1]} (manifest textures.texels)",
    )
    _check_level_texels(folder / "manifest.json", where["texels"], tex["texels"], levels, model)
    need(
        tex["lobes"].shape == (model["maxLobes"], atlas_h, atlas_w, 4),
        "lobes",
        "expected maxLobes layers of the texels atlas's size, RGBA",
    )
    need(tex["lobes"][..., 3].max() < j, "lobes", f"lobe indices beyond the table's {j}")
    rows = max(1, -(-j // LOBES_PER_ROW))
    need(
        tex["lobeTable"].shape == (rows, TABLE_WIDTH, 4),
        "lobeTable",
        f"expected {TABLE_WIDTH}×{rows} texels for {j} lobes",
    )
    residual = tex.get("residual")
    need(
        (residual is None) == (model["residual"] == "none"),
        "residual",
        f"residual mode {model['residual']} and the residual texture disagree",
    )
    if residual is not None:
        layers = sum(lv.clusters * (1 + lv.lpca_components) for lv in levels)
        need(
            residual.shape == (layers, len(light_dirs), len(view_dirs), 3),
            "residual",
            f"expected {layers} layers (Σ clusters·(1 + lpcaComponents) over manifest field "
            f"levels) of {len(view_dirs)}×{len(light_dirs)} RGB",
        )
        for i, lv in enumerate(levels):
            end = lv.residual_layer + lv.clusters * (1 + lv.lpca_components)
            if end > len(residual):
                raise SPMMError(
                    f"{folder / 'manifest.json'}: field levels/{i}/residualLayer: layers "
                    f"{lv.residual_layer}…{end - 1} of level {i} lie beyond the residual "
                    f"texture's {len(residual)}"
                )
    lpca = tex.get("lpca")
    need((lpca is None) == (k == 0), "lpca", "LPCA components and the lpca texture disagree")
    if lpca is not None:
        need(
            lpca.shape == (-(-k // 4), atlas_h, atlas_w, 4),
            "lpca",
            f"expected {-(-k // 4)} layers of the texels atlas's size, RGBA",
        )
    families = np.rint(tex["lobeTable"][..., 0].reshape(-1, 2)[:j, 0].astype(np.float32))
    need(
        families.min() >= 0 and families.max() < len(FAMILY_NAMES),
        "lobeTable",
        "unknown lobe family index",
    )
    packed = PackedMaterial(
        texels=tex["texels"],
        lobes=tex["lobes"],
        lobe_table=tex["lobeTable"],
        residual=residual,
        lpca=lpca,
        lobe_count=j,
        clusters=c,
        lpca_components=k,
        residual_mode=model["residual"],
        families=tuple(model["families"]),
        levels=levels,
    )
    relief, steps, refinements = _relief(folder, manifest, tex, where)
    method = (manifest.get("relief") or {}).get("method", "rectified")
    data = EvaluationData(packed, light_tri, view_tri, relief, steps, refinements, method)
    return data, manifest


def _relief(folder, manifest, tex, where):
    """(Relief of the packed halves or None, steps, refinements): manifest field relief and the
    height and horizon textures (issue 14, docs/format.md), their agreement checked."""
    from spmm.core.relief import Relief

    spec = manifest.get("relief")
    path = folder / "manifest.json"
    if (spec is None) != ("height" not in tex):
        raise SPMMError(f"{path}: field relief and texture height must come together")
    if spec is None:
        if "horizon" in tex:
            raise SPMMError(f"{path}: texture horizon without field relief")
        return None, 0, 0
    t = manifest["texels"]
    height = tex["height"]
    if height.shape != (t["height"], t["width"], 1):
        raise SPMMError(
            f"{where['height']}: expected {t['width']}×{t['height']} texels, one channel"
        )
    height = height[..., 0].astype(np.float32)
    if not np.all(np.isfinite(height)) or height.min() < 0:
        raise SPMMError(f"{where['height']}: heights must be finite and ≥ 0")
    if float(height.max()) != float(spec["heightMax"]):
        raise SPMMError(
            f"{path}: field relief/heightMax is {spec['heightMax']}; the height texture's "
            f"largest value is {float(height.max())}"
        )
    if bool(spec["shadowing"]) != ("horizon" in tex):
        raise SPMMError(f"{path}: field relief/shadowing and texture horizon disagree")
    horizon = None
    if "horizon" in tex:
        layers = tex["horizon"]
        if layers.shape != (2, t["height"], t["width"], 4):
            raise SPMMError(f"{where['horizon']}: expected 2 layers of {t['width']}×{t['height']}")
        horizon = layers.astype(np.float32).transpose(1, 2, 0, 3).reshape(*height.shape, 8)
    relief = Relief(height, horizon, float(spec["softness"]))
    return relief, int(spec["steps"]), int(spec["refinements"])


def _levels(path, manifest):
    """The PackedLevels of manifest.levels (or the one level a manifest without it has), each
    field checked against the layout of docs/format.md; errors name the field."""
    t, model = manifest["texels"], manifest["model"]
    entries = manifest.get("levels")
    if entries is None:
        entries = [
            {
                "level": 0,
                "x": 0,
                "y": 0,
                "width": t["width"],
                "height": t["height"],
                "clusters": manifest["clusters"],
                "maxLobes": model["maxLobes"],
                "lpcaComponents": model["lpcaComponents"],
                "residualLayer": 0,
            }
        ]
    rects, _ = atlas_rects(t["width"], t["height"], len(entries))
    out = []
    for i, e in enumerate(entries):

        def bad(name, what, i=i, e=e):
            raise SPMMError(f"{path}: field levels/{i}/{name} is {e.get(name)!r}; {what}")

        if e["level"] != i:
            bad("level", f"expected {i} (levels are listed in order, level 0 first)")
        x, y, w, h = rects[i]
        for name, value in (("width", w), ("height", h)):
            size = t[name]
            if e[name] != value or (value << i) != size:
                bad(name, f"level {i} of a {t['width']}×{t['height']} material is {w}×{h}")
        for name, value in (("x", x), ("y", y)):
            if e[name] != value:
                bad(name, f"level {i} lies at ({x}, {y}) in the atlas (docs/format.md)")
        for name, top in (
            ("clusters", manifest["clusters"]),
            ("maxLobes", model["maxLobes"]),
            ("lpcaComponents", model["lpcaComponents"]),
        ):
            if e[name] > top or (i == 0 and e[name] != top):
                also = "equal to" if i == 0 else "at most"
                bad(name, f"expected {also} the model's {top} (level 0's)")
        if i == 0 and e["residualLayer"] != 0:
            bad("residualLayer", "expected 0 (level 0's clusters come first)")
        out.append(
            PackedLevel(
                i,
                x,
                y,
                w,
                h,
                e["clusters"],
                e["maxLobes"],
                e["lpcaComponents"],
                e["residualLayer"],
            )
        )
    return tuple(out)


def _check_level_texels(manifest_path, path, texels, levels, model):
    """Every level's cluster ids below its clusters and lobe counts at most its maxLobes, and
    the atlas zero outside the levels."""
    inside = np.zeros(texels.shape[:2], bool)
    for i, lv in enumerate(levels):
        block = texels[lv.y : lv.y + lv.height, lv.x : lv.x + lv.width]
        inside[lv.y : lv.y + lv.height, lv.x : lv.x + lv.width] = True
        if block[..., 0].max() >= lv.clusters:
            raise SPMMError(
                f"{path}: level {i} holds cluster ids up to {int(block[..., 0].max())}, beyond "
                f"its {lv.clusters} ({manifest_path}: field levels/{i}/clusters)"
            )
        if block[..., 1].max() > lv.max_lobes:
            raise SPMMError(
                f"{path}: level {i} holds lobe counts up to {int(block[..., 1].max())}, above "
                f"its {lv.max_lobes} ({manifest_path}: field levels/{i}/maxLobes)"
            )
    if texels[~inside].any():
        raise SPMMError(f"{path}: non-zero texels outside every level of the atlas")
