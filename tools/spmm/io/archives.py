"""BTF and model archives (.npz): the full-precision files between the tool's steps
(synth → BTF archive → fit → model archive → pack).

Reading checks an archive before and after numpy decodes it: every member's declared size
against the memory budget and the expansion limit (spmm.io.memory_budget), every array header's
shape against the bytes the member holds, no object (pickled) arrays; then every field's dtype,
shape and values (spmm.core.array_checks, spmm.core.model_checks). Errors name the file and the
field.
"""

import json
import zipfile
import zlib
from pathlib import Path

import numpy as np

from spmm.core.array_checks import real_array, unit_vectors
from spmm.core.btf import BTF
from spmm.errors import SPMMError
from spmm.io.atomic import atomic_file
from spmm.io.memory_budget import check_allocation, check_expansion, check_texels

BTF_FORMAT = "spmm-abrdf"
_ZIP_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError)


def _save(path, **arrays):
    with atomic_file(path) as tmp:
        with open(tmp, "wb") as f:
            np.savez_compressed(f, **arrays)


def _check_members(path, archive):
    """Refuse members whose declared sizes pass the budget or the expansion limit, whose array
    headers claim more data than they hold, or which hold object arrays."""
    total = 0
    for info in archive.infolist():
        field = info.filename.removesuffix(".npy")
        where = f"{path}: field {field}"
        check_expansion(where, info.file_size, info.compress_size)
        total += info.file_size
        try:
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                read_header = (
                    np.lib.format.read_array_header_1_0
                    if version == (1, 0)
                    else np.lib.format.read_array_header_2_0
                )
                shape, _, dtype = read_header(member)
                header = member.tell()
        except _ZIP_ERRORS as e:
            raise SPMMError(f"{where}: not a readable array ({e})") from None
        if dtype.hasobject:
            raise SPMMError(f"{where}: an object array (pickled Python objects), refused")
        needed = int(np.prod(shape, dtype=np.float64) * dtype.itemsize)
        if needed > info.file_size - header:
            raise SPMMError(
                f"{where}: its header declares shape {shape} of {dtype} ({needed} bytes), but "
                f"the member holds {info.file_size - header}"
            )
    check_allocation(str(path), "loading its arrays", total)


def _load(path, expected_format):
    path = Path(path)
    if not path.exists():
        raise SPMMError(f"{path}: no such file")
    try:
        with zipfile.ZipFile(path) as archive:
            _check_members(path, archive)
        archive = np.load(path, allow_pickle=False)
    except (OSError, zipfile.BadZipFile, ValueError) as e:
        raise SPMMError(f"{path}: not a readable .npz archive ({e})") from None
    arrays = {}
    with archive:
        for k in archive.files:
            try:
                arrays[k] = archive[k]
            except _ZIP_ERRORS as e:
                raise SPMMError(f"{path}: field {k}: not a readable array ({e})") from None
    fmt = arrays.get("format")
    fmt = str(fmt) if fmt is not None and fmt.dtype.kind == "U" and fmt.ndim == 0 else fmt
    if fmt != expected_format:
        raise SPMMError(f"{path}: field format is {fmt!r}, expected {expected_format!r}")
    return arrays


def archive_format(path):
    """The format field of an .npz archive (spmm-abrdf, spmm-model), or None when it is not an
    archive of the tool's; reads that one member only."""
    try:
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
            # a format is a short string: a larger member is not one of ours (nor read whole)
            if "format.npy" not in names or archive.getinfo("format.npy").file_size > 4096:
                return None
            with archive.open("format.npy") as member:
                value = np.lib.format.read_array(member, allow_pickle=False)
    except (*_ZIP_ERRORS, KeyError):
        return None
    return str(value) if value.dtype.kind == "U" and value.ndim == 0 else None


def _field(arrays, path, name):
    if name not in arrays:
        raise SPMMError(f"{path}: field {name} is missing")
    return arrays[name]


def _json_field(arrays, path, name):
    """The JSON object stored as a 0-d string array in field `name`."""
    value = _field(arrays, path, name)
    if value.dtype.kind != "U" or value.ndim != 0:
        raise SPMMError(f"{path}: field {name} is a {value.dtype} array, expected a JSON string")
    try:
        doc = json.loads(str(value))
    except json.JSONDecodeError as e:
        raise SPMMError(f"{path}: field {name} is not valid JSON ({e})") from None
    if not isinstance(doc, dict):
        raise SPMMError(f"{path}: field {name} is JSON {type(doc).__name__}, expected an object")
    return doc


def save_btf(path, btf):
    _save(
        path,
        format=np.array(BTF_FORMAT),
        abrdf=btf.abrdf,
        light_dirs=btf.light_dirs,
        view_dirs=btf.view_dirs,
        meta=np.array(json.dumps(btf.meta)),
    )


def load_btf(path):
    """BTF from an archive written by save_btf. abrdf must be floating point: an integer array's
    scale (8-bit codes or counts) is not known, so it is refused, as are complex values;
    directions may be integers (converted exactly) and must be unit vectors above the horizon."""
    a = _load(path, BTF_FORMAT)
    abrdf = real_array(_field(a, path, "abrdf"), path, "abrdf", dtype=None)
    if abrdf.ndim != 5 or abrdf.shape[-1] != 3:
        raise SPMMError(f"{path}: field abrdf has shape {abrdf.shape}, expected (H, W, L, V, 3)")
    check_texels(str(path), *abrdf.shape[:2])
    light_dirs = unit_vectors(_field(a, path, "light_dirs"), path, "light_dirs")
    view_dirs = unit_vectors(_field(a, path, "view_dirs"), path, "view_dirs")
    if abrdf.shape[2] != len(light_dirs) or abrdf.shape[3] != len(view_dirs):
        raise SPMMError(
            f"{path}: field abrdf has {abrdf.shape[2]} lights × {abrdf.shape[3]} views, but "
            f"light_dirs holds {len(light_dirs)} and view_dirs {len(view_dirs)}"
        )
    meta = _json_field(a, path, "meta") if "meta" in a else {}
    return BTF(abrdf, light_dirs, view_dirs, meta)


SPMM_MODEL_FORMAT = "spmm-model"
SPMM_MODEL_FIELDS = (
    "light_dirs",
    "view_dirs",
    "cluster",
    "lobe_family",
    "lobe_params",
    "lobe_normal",
    "lobe_twist",
    "lobe_cluster",
    "texel_lobes",
    "texel_weights",
    "residual_mean",
    "lpca_basis",
    "lpca_coeff",
)


MODEL_VERSION = 2


def _level_field(level, name):
    """Archive field of a pyramid level's array: level 0 keeps the plain names (archives from
    before the pyramid are one level), level k ≥ 1 has them prefixed "level{k}_"."""
    return name if level == 0 else f"level{level}_{name}"


def _relief_fields(relief):
    """Archive fields of a Relief (spmm.core.relief; issue 14): relief_height, and with
    shadowing relief_horizon and relief_softness. None: no fields (no relief)."""
    if relief is None:
        return {}
    out = {
        "relief_height": np.asarray(relief.height, np.float32),
        "relief_method": np.array(relief.method),
    }
    if relief.horizon is not None:
        out["relief_horizon"] = np.asarray(relief.horizon, np.float32)
        out["relief_softness"] = np.array(float(relief.softness))
    return out


def load_relief(path):
    """The model's Relief, or None when it has none (fitted flat or before issue 14); the
    fields are checked against level 0's size and named when wrong."""
    from spmm.core.relief import Relief

    a = _load(path, SPMM_MODEL_FORMAT)
    if "relief_height" not in a:
        return None
    size = tuple(a["cluster"].shape)
    height = np.asarray(a["relief_height"])
    if height.shape != size or height.dtype.kind != "f" or not np.all(np.isfinite(height)):
        raise SPMMError(
            f"{path}: field relief_height must be finite floats of the model's {size} texels"
        )
    if height.size and height.min() < 0:
        raise SPMMError(f"{path}: field relief_height holds negative heights ({height.min():g})")
    horizon = a.get("relief_horizon")
    softness = 0.1
    if horizon is not None:
        if horizon.shape != (*size, 8) or not np.all(np.isfinite(horizon)):
            raise SPMMError(f"{path}: field relief_horizon must be finite, shape {(*size, 8)}")
        softness = float(a.get("relief_softness", np.array(0.1)))
        if not 0 < softness < 1.6:
            raise SPMMError(f"{path}: field relief_softness {softness} must be in (0, π/2)")
    method = a.get("relief_method", np.array("rectified"))
    method = str(method) if method.dtype.kind == "U" and method.ndim == 0 else None
    if method not in ("rectified", "reprojection") or (
        method == "reprojection" and horizon is not None
    ):
        raise SPMMError(
            f"{path}: field relief_method must be rectified or reprojection (reprojection "
            "without relief_horizon)"
        )
    return Relief(height.astype(np.float32), None if horizon is None else horizon, softness, method)


def save_spmm_model(path, model, report, levels=(), relief=None):
    """Full-precision SPMM archive (format spmm-model, version MODEL_VERSION): the model
    (level 0) and the coarser levels of its prefiltered pyramid (spmm.core.pyramid), if any,
    with field pyramid_levels giving their count; and its Relief, if any (load_relief)."""
    from spmm.core.spmm_model import FAMILY_NAMES

    models = [model, *levels]
    arrays = {
        _level_field(k, name): getattr(m, name)
        for k, m in enumerate(models)
        for name in SPMM_MODEL_FIELDS
    }
    _save(
        path,
        format=np.array(SPMM_MODEL_FORMAT),
        version=np.array(MODEL_VERSION),
        families=np.array(FAMILY_NAMES),
        report=np.array(json.dumps(report)),
        pyramid_levels=np.array(len(models)),
        **arrays,
        **_relief_fields(relief),
    )


def load_spmm_model(path):
    """(SPMMModel of level 0, report dict); every field checked (spmm.core.model_checks)."""
    models, report = load_spmm_levels(path, levels=1)
    return models[0], report


def load_spmm_levels(path, levels=None):
    """([SPMMModel per pyramid level, level 0 first], report dict); an archive without field
    pyramid_levels is one level. levels: read only the first this many. Every level's fields
    are checked (spmm.core.model_checks) and must share level 0's directions; level k must be
    level 0's size halved k times."""
    from spmm.constants import MAX_LEVELS
    from spmm.core.model_checks import validate_model_fields
    from spmm.core.spmm_model import FAMILY_NAMES, SPMMModel

    a = _load(path, SPMM_MODEL_FORMAT)
    version = _field(a, path, "version")
    if version.ndim != 0 or version.dtype.kind not in "iu" or int(version) != MODEL_VERSION:
        raise SPMMError(
            f"{path}: field version is {version.tolist()!r}; this tool reads model version "
            f"{MODEL_VERSION} (fit the BTF again with spmm fit)"
        )
    count = a.get("pyramid_levels", np.array(1))
    if count.ndim != 0 or count.dtype.kind not in "iu" or not 1 <= int(count) <= MAX_LEVELS:
        raise SPMMError(
            f"{path}: field pyramid_levels is {count.tolist()!r}; expected an integer in "
            f"1…{MAX_LEVELS}"
        )
    count = int(count) if levels is None else min(int(count), levels)
    families = _field(a, path, "families")
    if families.dtype.kind != "U" or tuple(str(f) for f in families.ravel()) != FAMILY_NAMES:
        raise SPMMError(
            f"{path}: field families lists {families.tolist()}, not {list(FAMILY_NAMES)}"
        )
    models = []
    for k in range(count):
        names = {name: _level_field(k, name) for name in SPMM_MODEL_FIELDS}
        missing = [n for n in names.values() if n not in a]
        if missing:
            raise SPMMError(f"{path}: fields missing: {', '.join(missing)}")
        where = str(path) if k == 0 else f"{path} (pyramid level {k})"
        fields = validate_model_fields({name: a[f] for name, f in names.items()}, where)
        model = SPMMModel(**fields)
        if k:
            h, w = models[0].size
            if model.size != (h >> k, w >> k) or (h >> k) << k != h or (w >> k) << k != w:
                raise SPMMError(
                    f"{path}: field {names['cluster']} is {model.size[1]}×{model.size[0]} "
                    f"texels; level {k} of a {w}×{h} model is {w >> k}×{h >> k}"
                )
            for name in ("light_dirs", "view_dirs"):
                if not np.array_equal(getattr(model, name), getattr(models[0], name)):
                    raise SPMMError(f"{path}: field {names[name]} differs from level 0's {name}")
        models.append(model)
    report = _json_field(a, path, "report")
    return models, report
