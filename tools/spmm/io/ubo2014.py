"""UBO2014 `.btf` files (Bonn's binary format): DFMF and FMF, read and written.

Layout (little endian; as Bonn's cgbonn/btflib reads it, checked against zeroeffects/btf):
- signature: `!DFMF08FC` or `!FMF06FC` / `!FMF12FCE`, then an optional `R` (rotations follow);
- common header: u32 size (bytes of this header), u32 version, char[80] × 3 (measurement setup,
  image sensor, light source), f32 pixels per mm, f32 rgb scale[3]; version > 1: u32 cosine
  flag; > 2: u32 length + XML text; > 3: u32 channel count + length-prefixed channel names;
- sampling: u32 views; per view f32 θ, f32 φ (radians), u32 lights, lights × (f32 θ, f32 φ);
- u32 width, u32 height; with `R`: u32 count + count × 3×3 f32;
- DFMF: u32 components, i32 colour model, f32 mean[3], f32 transform[3][3], then per channel:
  u8 scalar size (2 half, 4 float, 8 double), u32 components, u32 rows (views·lights), u32 cols
  (width·height), S, U[rows][components], SxV[cols][components];
- FMF: (FMF1: u8 header version; ≥ 1: u32 dynamic-range flag; ≥ 2: u32 w, h + u16 height map),
  u32 components, u8 scalar size, u32 components, u32 rows (views·lights·channels), u32 cols,
  S, U, SxV; channel c of (view, light) is row (view·lights + light)·channels + c.
value = Σ_k U[row, k]·SxV[col, k], row = view·lights + light, col = y·width + x; then the colour
model is undone. Model 11 (Ylog, U/Y, V/Y) follows btflib's undecorrelate.m: Y = exp(c0) − ε,
U = c1·(Y + ε), V = c2·(Y + ε), ε = 1e-5, then YUV → RGB. (zeroeffects' btf.hh writes
U = c1·Y + ε instead; btflib is Bonn's own code, so it wins.)

Rows: col = y·width + x with y along v, as in our ABRDF arrays (btf.hh flips rows after reading
to get image order, so the file's origin is at the bottom).
"""

import io
import struct
from pathlib import Path

import numpy as np

from spmm.core.btf import BTF
from spmm.core.directions import spherical_to_cartesian
from spmm.errors import SPMMError
from spmm.io.atomic import atomic_file
from spmm.io.memory_budget import (
    MAX_FACTORISED_EXPANSION,
    check_allocation,
    check_expansion,
    check_texels,
)
from spmm.io.progress import progress_bar
from spmm.io.storage import allocate_abrdf, store

DFMF = b"!DFMF08FC"
FMF0 = b"!FMF06FC"
FMF1 = b"!FMF12FCE"
DRR_EPS = 1e-5
YUV_TO_RGB = np.array([[1.0, 0.0, 1.13983], [1.0, -0.39465, -0.5806], [1.0, 2.03211, 0.0]])
RGB_TO_YUV = np.linalg.inv(YUV_TO_RGB)
SCALARS = {2: np.float16, 4: np.float32, 8: np.float64}
COLOUR_MODELS = {0: "RGB", 11: "Ylog-U/Y-V/Y"}


class _Reader:
    """Bounds-checked little-endian reads; errors name the file, the field and the offset."""

    def __init__(self, data, name):
        self.data, self.name, self.pos = data, name, 0

    def take(self, n, field):
        if self.pos + n > len(self.data):
            raise SPMMError(
                f"{self.name}: truncated: {field} needs {n} bytes at offset "
                f"{self.pos}, the file ends at {len(self.data)}"
            )
        chunk = self.data[self.pos : self.pos + n]
        self.pos += n
        return chunk

    def unpack(self, fmt, field):
        s = struct.Struct("<" + fmt)
        values = s.unpack(self.take(s.size, field))
        return values[0] if len(values) == 1 else values

    def array(self, dtype, count, field):
        dtype = np.dtype(dtype).newbyteorder("<")
        return np.frombuffer(self.take(count * dtype.itemsize, field), dtype=dtype)


def _signature(r):
    head = bytes(r.data[:10])
    for sig in (DFMF, FMF1, FMF0):
        if head.startswith(sig):
            r.pos = len(sig)
            rotations = r.data[r.pos : r.pos + 1] == b"R"
            r.pos += int(rotations)
            return sig, rotations
    raise SPMMError(
        f"{r.name}: not a UBO2014 .btf file (signature {bytes(head)!r}; expected "
        f"{DFMF!r}, {FMF0!r} or {FMF1!r})"
    )


def _common_header(r):
    start = r.pos
    size, version = r.unpack("II", "header size and version")
    texts = [bytes(r.take(80, "header text")).split(b"\0")[0].decode("latin-1") for _ in range(3)]
    ppmm = r.unpack("f", "pixels per mm")
    rgb_scale = r.unpack("3f", "rgb scale")
    meta = {"version": version, "measurement_setup": texts[0], "image_sensor": texts[1]}
    meta.update(light_source=texts[2], pixels_per_mm=ppmm, rgb_scale=list(rgb_scale))
    channels = ["R", "G", "B"]
    if version > 1:
        meta["cosine_flag"] = r.unpack("I", "cosine flag")
    if version > 2:
        n = r.unpack("I", "XML length")
        meta["xml"] = bytes(r.take(n, "XML text")).decode("utf-8", "replace")
    if version > 3:
        count = r.unpack("I", "channel count")
        channels = []
        for _ in range(count):
            n = r.unpack("I", "channel name length")
            channels.append(bytes(r.take(n, "channel name")).decode("latin-1"))
    if r.pos - start != size:
        raise SPMMError(f"{r.name}: the common header says {size} bytes but holds {r.pos - start}")
    meta["channels"] = channels
    return meta


def _sampling(r):
    n_views = r.unpack("I", "view count")
    views, lights = [], None
    for v in range(n_views):
        views.append(r.unpack("2f", f"view {v} angles"))
        n_lights = r.unpack("I", f"light count of view {v}")
        block = r.array(np.float32, 2 * n_lights, f"light angles of view {v}").reshape(-1, 2)
        if lights is None:
            lights = block
        elif not np.array_equal(block, lights):
            raise SPMMError(f"{r.name}: view {v} has another light set; only one is supported")
    if not n_views or lights is None or not len(lights):
        raise SPMMError(f"{r.name}: the sampling holds no views or no lights")
    return np.array(views, np.float64), lights.astype(np.float64)


def _to_dirs(angles_rad):
    return spherical_to_cartesian(np.degrees(angles_rad[:, 0]), np.degrees(angles_rad[:, 1]))


def _factors(r, channel, rows, cols, scalar=None, components=None):
    """(U, SxV) float32 of one channel (DFMF) or of the shared factorisation (FMF)."""
    if scalar is None:
        scalar = r.unpack("B", f"scalar size of channel {channel}")
        components = r.unpack("I", f"component count of channel {channel}")
    if scalar not in SCALARS:
        raise SPMMError(f"{r.name}: scalar size {scalar} of channel {channel} is not 2, 4 or 8")
    if components < 1:
        raise SPMMError(
            f"{r.name}: component count of channel {channel} is {components}; a factorisation "
            "holds at least one component"
        )
    n_rows, n_cols = r.unpack("II", f"matrix size of channel {channel}")
    if (n_rows, n_cols) != (rows, cols):
        raise SPMMError(
            f"{r.name}: channel {channel} has a {n_rows}×{n_cols} matrix, the "
            f"sampling and size need {rows}×{cols}"
        )
    dtype = SCALARS[scalar]
    r.array(dtype, components, f"singular values of channel {channel}")
    u = r.array(dtype, rows * components, f"U of channel {channel}").reshape(rows, components)
    sxv = r.array(dtype, cols * components, f"SxV of channel {channel}").reshape(cols, components)
    return u.astype(np.float32), sxv.astype(np.float32)


def _undo_colour_model(values, model, mean, transform, name):
    """(…, 3) decorrelated channel values → linear RGB."""
    if model == 0:
        return values
    if model == 11:
        y = np.exp(values[..., 0]) - DRR_EPS
        yuv = np.stack([y, values[..., 1] * (y + DRR_EPS), values[..., 2] * (y + DRR_EPS)], -1)
        return yuv @ YUV_TO_RGB.T.astype(np.float32)
    if model == 3:  # PCA: values · transform + mean (btflib)
        return values @ transform + mean
    raise SPMMError(
        f"{name}: colour model {model} is not supported (supported: 0 RGB, 3 PCA, 11 Ylog-U/Y-V/Y)"
    )


def _map(path):
    """The file's bytes, memory mapped: the factor matrices are read (and converted) one channel
    at a time rather than held twice in memory."""
    import mmap

    with open(path, "rb") as f:
        if f.seek(0, 2) == 0:
            return memoryview(b"")
        return memoryview(mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ))


def decode_values(coded, model, mean, transform, drr, where):
    """RGB of values U @ SxVᵀ as the file codes them: its colour model undone, then its dynamic
    range reduction (read_ubo2014 a view at a time, spmm.io.factorised_texels a chunk)."""
    rgb = _undo_colour_model(coded, model, mean, transform, where)
    return np.exp(rgb) - DRR_EPS if drr else rgb


def parse_ubo2014(path):
    """The parsed file without decoding it: a dict with data (the mapped bytes), meta, lights and
    views (angles in radians), width, height, model, mean, transform, drr and factors (per channel
    (U (rows, K), SxV (cols, K)) float32, rows view·L + light, cols y·W + x)."""
    path = Path(path)
    try:
        data = _map(path)
    except FileNotFoundError:
        raise SPMMError(f"{path}: no such file") from None
    r = _Reader(data, str(path))
    sig, rotations = _signature(r)
    meta = _common_header(r)
    views, lights = _sampling(r)
    for kind, angles in (("view", views), ("light", lights)):
        bad = ~(angles[:, 0] < np.pi / 2) | ~np.isfinite(angles).all(axis=1)  # NaN counts
        if bad.any():
            i = int(np.argmax(bad))
            theta, phi = np.degrees(angles[i])
            raise SPMMError(
                f"{path}: {kind} {i} at θ = {theta:.6g}°, φ = {phi:.6g}° is not a direction "
                "above the horizon; every measured direction must have a finite θ < 90°"
            )
    width, height = r.unpack("II", "width and height")
    check_texels(str(path), height, width)
    if rotations:
        n = r.unpack("I", "rotation count")
        r.take(36 * n, "rotations")
    n_l, n_v, channels = len(lights), len(views), len(meta["channels"])
    if channels != 3:
        raise SPMMError(f"{path}: {channels} channels ({meta['channels']}); only 3 are supported")
    rows, cols = n_v * n_l, width * height
    model, mean, transform, drr = 0, np.zeros(3, np.float32), np.eye(3, dtype=np.float32), 0
    if sig == DFMF:
        r.unpack("I", "component count")
        model = r.unpack("i", "colour model")
        mean = np.array(r.unpack("3f", "colour mean"), np.float32)
        transform = r.array(np.float32, 9, "colour transform").reshape(3, 3)
        factors = [_factors(r, c, rows, cols) for c in range(3)]
    else:
        if sig == FMF1:
            header_version = r.unpack("B", "FMF header version")
            if header_version >= 1:
                drr = r.unpack("I", "dynamic range flag")
            if header_version >= 2:
                hw, hh = r.unpack("II", "height map size")
                r.take(2 * hw * hh, "height map")
            if header_version >= 3:
                raise SPMMError(f"{path}: FMF header version {header_version} is not supported")
        n0 = r.unpack("I", "component count")
        scalar = r.unpack("B", "scalar size")
        n1 = r.unpack("I", "component count")
        u, sxv = _factors(r, "all", rows * 3, cols, scalar, max(1, min(n0, n1)))
        factors = [(u[c::3], sxv) for c in range(3)]
    if r.pos != len(data):
        raise SPMMError(f"{path}: {len(data) - r.pos} unexpected bytes after the data")

    return {
        "data": data,
        "meta": meta,
        "signature": sig,
        "lights": lights,
        "views": views,
        "width": width,
        "height": height,
        "model": model,
        "mean": mean,
        "transform": transform,
        "drr": drr,
        "factors": factors,
    }


def read_ubo2014(path, storage="auto", memmap=None, progress=True):
    """BTF from a UBO2014 `.btf` file (DFMF or FMF)."""
    path = Path(path)
    parsed = parse_ubo2014(path)
    data, meta, lights, views = (parsed[k] for k in ("data", "meta", "lights", "views"))
    width, height, model, drr = (parsed[k] for k in ("width", "height", "model", "drr"))
    mean, transform, factors, sig = (
        parsed[k] for k in ("mean", "transform", "factors", "signature")
    )
    n_l, n_v = len(lights), len(views)
    # The declared sizes are now known to match the file; bound what they expand to.
    decoded = height * width * n_l * n_v * 3 * 4
    check_expansion(str(path), decoded, len(data), MAX_FACTORISED_EXPANSION, floor=0)
    out = allocate_abrdf((height, width, n_l, n_v, 3), storage, memmap, where=str(path))
    # One view at a time: the (L, H·W, 3) float32 block and about three temporaries of its size.
    held = 0 if memmap is not None else out.nbytes
    check_allocation(str(path), "decoding one view", 4 * n_l * width * height * 3 * 4, held)
    with progress_bar(n_v, "decoding views", progress, unit="view") as bar:
        for v in range(n_v):
            block = np.stack(
                [u[v * n_l : (v + 1) * n_l] @ sxv.T for u, sxv in factors], axis=-1
            )  # (L, H·W, 3)
            rgb = decode_values(block, model, mean, transform, drr, str(path))
            rgb = rgb.reshape(n_l, height, width, 3).transpose(1, 2, 0, 3)
            if not np.all(np.isfinite(rgb)):
                raise SPMMError(f"{path}: view {v} decodes to NaN or infinite values")
            store(out, (slice(None), slice(None), slice(None), v), rgb, f"{path} view {v}")
            bar.update(1)
    meta.update(source=str(path), layout="ubo2014", signature=sig.decode(), colour_model=model)
    return BTF(out, _to_dirs(lights), _to_dirs(views), meta)


# --- writing ----------------------------------------------------------------------------------


def _encode_colour_model(rgb, model):
    if model == 0:
        return rgb
    if model == 11:
        yuv = rgb @ RGB_TO_YUV.T
        y = np.maximum(yuv[..., 0], 0.0)
        return np.stack(
            [np.log(y + DRR_EPS), yuv[..., 1] / (y + DRR_EPS), yuv[..., 2] / (y + DRR_EPS)], -1
        )
    raise SPMMError(f"--color-model: {model} cannot be written (0 or 11)")


def _factorise(matrix, components, seed):
    """(U, SxV) with U @ SxV.T ≈ matrix. components None: exact identity factorisation (U = the
    matrix, SxV = I, or the transpose, whichever is smaller), lossless at the size of a full SVD;
    otherwise a truncated randomised SVD (scikit-learn)."""
    rows, cols = matrix.shape
    if components is None:
        if cols <= rows:
            return matrix, np.eye(cols, dtype=matrix.dtype)
        return np.eye(rows, dtype=matrix.dtype), matrix.T
    from sklearn.utils.extmath import randomized_svd

    k = min(components, rows, cols)
    u, s, vt = randomized_svd(matrix, k, random_state=seed)
    return u.astype(matrix.dtype), (vt.T * s).astype(matrix.dtype)


def _pad(text, n=80):
    raw = text.encode("latin-1", "replace")[: n - 1]
    return raw + b"\0" * (n - len(raw))


CHUNK_TEXELS = 4096  # texels encoded at a time when streaming a large BTF to disk


def _header(btf, signature, channels):
    xml = f'<spmm source="{btf.meta.get("source", "synthetic")}"/>'.encode()
    header = io.BytesIO()
    header.write(struct.pack("<I", 4))
    header.write(_pad("spmm synthetic") + _pad("none") + _pad("none"))
    header.write(struct.pack("<f3f", float(btf.meta.get("pixels_per_mm", 0.0)), 1.0, 1.0, 1.0))
    header.write(struct.pack("<I", 0))  # cosine flag: values include cos θ_i already
    header.write(struct.pack("<I", len(xml)) + xml)
    header.write(struct.pack("<I", 3))
    for c in channels:
        header.write(struct.pack("<I", len(c)) + c.encode())
    body = header.getvalue()
    return signature + struct.pack("<I", 4 + len(body)) + body


def _sampling_bytes(btf):
    def angles(dirs):
        d = np.asarray(dirs, np.float64)
        return np.stack([np.arccos(np.clip(d[:, 2], -1, 1)), np.arctan2(d[:, 1], d[:, 0])], -1)

    la, va = angles(btf.light_dirs).astype("<f4"), angles(btf.view_dirs).astype("<f4")
    h, w = btf.abrdf.shape[:2]
    parts = [struct.pack("<I", len(va))]
    for v in range(len(va)):
        parts.append(va[v].tobytes() + struct.pack("<I", len(la)) + la.tobytes())
    parts.append(struct.pack("<II", w, h))
    return b"".join(parts)


def _coded_texels(btf, start, stop, colour_model):
    """Colour-coded values of texels start…stop (col order y·W + x) as (n, rows, 3), rows in the
    file's order view·L + light."""
    h, w, n_l, n_v, _ = btf.abrdf.shape
    flat = btf.abrdf.reshape(h * w, n_l, n_v, 3)
    block = np.asarray(flat[start:stop], np.float64).transpose(0, 2, 1, 3)  # (n, V, L, 3)
    return _encode_colour_model(block, colour_model).reshape(stop - start, n_v * n_l, 3)


def _write_dfmf(f, btf, colour_model, components, scalar, seed, progress):
    """Write the DFMF payload channel by channel, streaming texels in chunks so that a Bonn-sized
    BTF never exists as a float64 matrix in memory."""
    h, w, n_l, n_v, _ = btf.abrdf.shape
    rows, cols = n_v * n_l, h * w
    le = np.dtype(SCALARS[scalar]).newbyteorder("<")
    k_all = min(rows, cols) if components is None else min(components, rows, cols)
    f.write(struct.pack("<Ii3f", k_all, colour_model, 0.0, 0.0, 0.0))
    f.write(np.eye(3, dtype="<f4").tobytes())
    chunks = [(a, min(a + CHUNK_TEXELS, cols)) for a in range(0, cols, CHUNK_TEXELS)]
    with progress_bar(3 * len(chunks), "encoding channels", progress, unit="chunk") as bar:
        for c in range(3):
            if components is None and cols > rows:
                # Exact: U = I (rows × rows), SxV = Mᵀ, written texel chunk by texel chunk.
                f.write(struct.pack("<BIII", scalar, rows, rows, cols))
                f.write(np.ones(rows, le).tobytes())
                for r in range(0, rows, 1024):
                    block = np.zeros((min(1024, rows - r), rows), le)
                    block[np.arange(len(block)), r + np.arange(len(block))] = 1
                    f.write(block.tobytes())
                for a, b in chunks:
                    f.write(_coded_texels(btf, a, b, colour_model)[..., c].astype(le).tobytes())
                    bar.update(1)
                continue
            dtype = SCALARS[scalar] if scalar > 2 else np.float32
            size = rows * cols * np.dtype(dtype).itemsize
            # The matrix, and the SVD's factors and workspace of about its size again.
            check_allocation(
                "--layout ubo2014", "one channel's factor matrix", 2 * size, btf.abrdf.nbytes
            )
            matrix = np.empty((rows, cols), dtype)
            for a, b in chunks:
                matrix[:, a:b] = _coded_texels(btf, a, b, colour_model)[..., c].T
                bar.update(1)
            u, sxv = _factorise(matrix, components, seed)
            k = u.shape[1]
            f.write(struct.pack("<BIII", scalar, k, rows, cols))
            for a in (np.ones(k), u, sxv):
                f.write(np.ascontiguousarray(a).astype(le).tobytes())


def _write_fmf(f, btf, components, scalar, seed):
    """FMF0 payload: one factorisation shared by the channels (rows view·L + light, × 3)."""
    h, w, n_l, n_v, _ = btf.abrdf.shape
    rows, cols = n_v * n_l, h * w
    # float64 codes of every value, the matrix and the factorisation's copies of it.
    check_allocation("FMF", "the factor matrix", 3 * rows * cols * 3 * 8, btf.abrdf.nbytes)
    coded = _coded_texels(btf, 0, cols, 0)  # (cols, rows, 3)
    matrix = coded.transpose(1, 2, 0).reshape(rows * 3, cols).astype(SCALARS[scalar])
    u, sxv = _factorise(matrix, components, seed)
    k = u.shape[1]
    le = np.dtype(SCALARS[scalar]).newbyteorder("<")
    f.write(struct.pack("<IBIII", k, scalar, k, rows * 3, cols))
    for a in (np.ones(k), u, sxv):
        f.write(np.ascontiguousarray(a).astype(le).tobytes())


def _write(f, btf, colour_model=0, components=None, scalar=4, seed=0, fmf=False, progress=True):
    if fmf and colour_model:
        raise SPMMError("FMF files hold RGB only (--color-model 0)")
    if scalar not in SCALARS:
        raise SPMMError(f"--scalar: {scalar} is not 2, 4 or 8")
    channels = ["R", "G", "B"] if colour_model == 0 else ["Y", "U/Y", "V/Y"]
    f.write(_header(btf, FMF0 if fmf else DFMF, channels))
    f.write(_sampling_bytes(btf))
    if fmf:
        _write_fmf(f, btf, components, scalar, seed)
    else:
        _write_dfmf(f, btf, colour_model, components, scalar, seed, progress)


def encode_ubo2014(btf, **options):
    """Bytes of a DFMF `.btf` (or, with fmf=True, FMF0) holding `btf`; options as write_ubo2014."""
    out = io.BytesIO()
    _write(out, btf, **options)
    return out.getvalue()


def write_ubo2014(btf, path, **options):
    """Write `btf` as a DFMF `.btf` file, atomically, streaming large BTFs.

    options: colour_model (0 RGB, 11 Ylog-U/Y-V/Y), components (None: exact factorisation;
    K: truncated randomised SVD), scalar (2, 4 or 8 bytes), seed, fmf, progress.
    """
    with atomic_file(path) as tmp, open(tmp, "wb") as f:
        _write(f, btf, **options)
