"""Equirectangular HDR environments (issue 15) as files: Radiance RGBE `.hdr` (float in, 8-bit
shared exponent stored) and OpenEXR `.exr` (half float, zip compressed), both of which three's
HDRLoader and EXRLoader read (src/environment/parseEnvironment.js). Arrays are (H, W, 3) linear
RGB, rows from the top, as the files store them."""

from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from spmm.errors import SPMMError
from spmm.io.atomic import atomic_file
from spmm.io.images import read_image, write_encoded

# extension → OpenImageIO pixel type written
ENVIRONMENT_FORMATS = {".hdr": "float", ".exr": "half"}


def environment_format(path):
    """The pixel type written for `path` (by its extension); refuses any other extension."""
    suffix = Path(path).suffix.lower()
    if suffix not in ENVIRONMENT_FORMATS:
        got = f"'{Path(path).suffix}'" if suffix else "no extension"
        raise SPMMError(
            f"{path}: an environment is written as .hdr (Radiance RGBE) or .exr (OpenEXR, "
            f"half float), not {got}"
        )
    return ENVIRONMENT_FORMATS[suffix]


def write_environment(path, array):
    """Write an (H, W, 3) finite, non-negative linear RGB map as .hdr or .exr, atomically (a
    temporary beside `path`, renamed into place; nothing is left on an error)."""
    pixel_type = environment_format(path)
    rgb = np.asarray(array)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.shape[0] < 1 or rgb.shape[1] < 1:
        raise SPMMError(f"{path}: an environment is (height, width, 3) RGB, not {rgb.shape}")
    if rgb.dtype.kind != "f":
        raise SPMMError(f"{path}: environment values have dtype {rgb.dtype}; expected floats")
    rgb = rgb.astype(np.float32)
    bad = ~np.isfinite(rgb) | (rgb < 0)
    if bad.any():
        r, c, k = (int(i) for i in np.argwhere(bad)[0])
        raise SPMMError(
            f"{path}: texel (column {c}, row {r}) channel {'RGB'[k]} is {rgb[r, c, k]}; an "
            "environment's radiance is finite and ≥ 0"
        )
    height, width, _ = rgb.shape
    spec = oiio.ImageSpec(width, height, 3, pixel_type)
    if pixel_type == "half":
        spec.attribute("compression", "zip")  # one of the codecs three's EXRLoader decodes
    with atomic_file(path) as tmp:
        write_encoded(tmp, spec, rgb)


def read_environment(path):
    """(H, W, 3) float32 linear RGB of a .hdr or .exr environment, rows from the top."""
    environment_format(path)
    return read_image(path)
