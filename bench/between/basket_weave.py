"""basket-weave: the benchmark's independently made material (issue 14), not one of the presets.

A 2/2 basket weave of round yarns (pairs of warp ends over pairs of weft picks), tall enough that
the yarns shift by several texels as the view tilts and shadow their neighbours under a low light:
made with the procedural renderer's primitives (spmm.core.procedural) but none of the presets'
code, so that what the fitter learned tuning on the presets does not show up in its score. Its
exact value is known at every (light, view) pair, as a preset's is. Isotropic Ward highlights on
bright, dyed yarns of two colours, with yarn-to-yarn tone variation.
"""

import numpy as np

from spmm.core.procedural.height_field import height_normals
from spmm.core.procedural.material import Material
from spmm.core.procedural.noise import smoothstep, value_noise

NAME = "basket-weave"
CELLS = 4  # basket cells across the sample (2 × 2 yarns each): 8 texels a yarn pair at 32²
RELIEF = 0.045  # yarn top above the lowest crossing, sample widths
WARP = np.array([0.55, 0.18, 0.06])  # linear RGB, rust
WEFT = np.array([0.62, 0.58, 0.42])  # linear RGB, straw
SHEEN = 0.06
ALPHA = 0.22
AMBIENT = 0.12


def _yarn(offset):
    """Round yarn profile in [0, 1] across the yarn; offset in yarn pitches from its axis."""
    return np.sqrt(np.clip(1.0 - (2.0 * offset) ** 2, 0.0, None))


def build(rng, x, y):
    """Warp yarns along y, weft along x; in each basket cell the warp pair lies over the weft
    pair in a checkerboard of cells, each yarn rising over and diving under with a smooth
    crimp; heights are the upper of the two yarn surfaces."""
    yarns = 2 * CELLS
    gx, gy = x * yarns, y * yarns
    cell = (np.floor(gx / 2) + np.floor(gy / 2)).astype(np.intp) % 2
    along_x = smoothstep(0.0, 1.0, np.abs(((gy / 2) % 1.0) - 0.5) * 2.0)
    warp_up = np.where(cell == 0, 1.0 - 0.6 * along_x, 0.4 + 0.6 * along_x)
    weft_up = 1.4 - warp_up
    tone = 1.0 + 0.1 * value_noise(rng.random((6, yarns)), np.floor(gx) / yarns, y)
    warp = RELIEF * warp_up * _yarn(gx - np.floor(gx) - 0.5)
    weft = RELIEF * weft_up * _yarn(gy - np.floor(gy) - 0.5)
    height = np.maximum(warp, weft)
    on_warp = warp >= weft
    normal = height_normals(height)
    axis = np.where(on_warp[..., None], np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    colour = np.where(on_warp[..., None], WARP * tone[..., None], WEFT)
    albedo = np.clip(colour * (0.7 + 0.3 * np.maximum(warp, weft)[..., None] / RELIEF), 0, 1)
    return Material(
        height=height,
        normal=normal,
        tangent=axis,
        albedo=albedo,
        spec_colour=np.broadcast_to(np.array([1.0, 1.0, 1.0]), albedo.shape),
        spec_weight=np.full(x.shape, SHEEN),
        roughness=np.full(x.shape, ALPHA),
        lobe="ward",
        anisotropy=1.0,
        ambient=AMBIENT,
    )
