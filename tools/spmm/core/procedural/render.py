"""render_preset and render_preset_view: the arguments checked, the scene built (or taken from
SCENES), then per view one march and one vectorised shading of all lights."""

import numpy as np

from spmm.core.procedural.presets import BUILDERS, PRESETS
from spmm.core.procedural.scene import scene_for
from spmm.core.procedural.shading import shade_view
from spmm.core.procedural.vectors import HORIZON, normalise


def check_preset(name, size):
    """The size as an int; ValueError for an unknown preset or a size that is not an int >= 1."""
    if name not in BUILDERS:  # the presets and any registered material (register_builder)
        raise ValueError(f"unknown procedural preset {name!r}; valid presets: {', '.join(PRESETS)}")
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 1:
        raise ValueError(f"size must be an integer >= 1 (texels per side), got {size!r}")
    return int(size)


def unit_directions(dirs, what):
    """(N, 3) float64 unit vectors; zero vectors are kept (they count as below the horizon)."""
    d = np.asarray(dirs, dtype=np.float64)
    if d.ndim != 2 or d.shape[1] != 3:
        raise ValueError(f"{what} must have shape (N, 3), got {d.shape}")
    if not np.all(np.isfinite(d)):
        raise ValueError(f"{what} must be finite")
    return normalise(d)


def view_block(scene, view, specular=True, ambient=True):
    """(size, size, L, 3) float32 block of one view (zeros below the horizon)."""
    size, count = scene.size, len(scene.lights)
    if view[2] <= HORIZON:
        return np.zeros((size, size, count, 3), np.float32)
    value = shade_view(scene, view, specular, ambient)  # (L, size², 3)
    return np.moveaxis(value, 0, 1).reshape(size, size, count, 3)


def meta(scene):
    """The JSON-serialisable description render_preset returns beside the values."""
    mat = scene.material
    return {
        "generator": "procedural",
        "preset": scene.name,
        "size": scene.size,
        "seed": int(scene.seed) if scene.seed is not None else None,
        "grid": scene.grid,
        "relief": float(mat.height.max()),
        "lobe": mat.lobe,
        "units": "sample width = 1 (heights too); reference plane z = 0 at the lowest point",
    }


def render_preset_view(
    name, size, light_dirs, view_dir, seed=0, *, shadows=True, specular=True, ambient=True
):
    """Render preset `name` for one view direction: (size, size, L, 3) float32.

    Lets a caller stream a large material view by view; the material grid and the per-light
    shadow maps are kept in SCENES between consecutive calls with the same (name, size, lights,
    seed, shadows). shadows, specular and ambient switch off the self-shadowing, the lobe or the
    ambient term, to look at one effect alone.
    """
    size = check_preset(name, size)
    lights = unit_directions(light_dirs, "light_dirs")
    view = unit_directions(np.reshape(view_dir, (1, 3)), "view_dir")[0]
    scene = scene_for(name, size, seed, lights, shadows)
    return view_block(scene, view, specular, ambient)


def render_preset(
    name,
    size,
    light_dirs,
    view_dirs,
    seed=0,
    out=None,
    progress=None,
    *,
    shadows=True,
    specular=True,
    ambient=True,
):
    """Render preset `name` at size × size texels for every (light, view) pair.

    light_dirs: (L, 3) unit vectors, view_dirs: (V, 3) unit vectors; directions with z <= 0 give
    0. out: optional preallocated (size, size, L, V, 3) array of any float dtype (a memmap too),
    filled in place; otherwise a float32 array is allocated. progress: optional callable, called
    with L after each view (the number of (light, view) images just completed). shadows,
    specular and ambient as in render_preset_view.
    Returns (abrdf, meta); meta is JSON-serialisable. Raises ValueError for an unknown preset
    (listing the valid ones), a size < 1, or misshapen directions or out.
    """
    size = check_preset(name, size)
    lights = unit_directions(light_dirs, "light_dirs")
    views = unit_directions(view_dirs, "view_dirs")
    shape = (size, size, len(lights), len(views), 3)
    if out is None:
        out = np.zeros(shape, np.float32)
    elif tuple(out.shape) != shape:
        raise ValueError(f"out must have shape {shape}, got {tuple(out.shape)}")
    scene = scene_for(name, size, seed, lights, shadows)
    for k, view in enumerate(views):
        out[:, :, :, k, :] = view_block(scene, view, specular, ambient)
        if progress is not None:
            progress(len(lights))
    return out, meta(scene)
