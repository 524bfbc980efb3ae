"""The procedural presets by name, and a preset sampled on a height-field grid."""

import numpy as np

from spmm.core.procedural import corduroy, denim, leather, wool_knit

# name → build(rng, x, y) -> Material; the order is the order `spmm synth` lists them in.
BUILDERS = {
    "wool-knit": wool_knit.build,
    "corduroy": corduroy.build,
    "leather": leather.build,
    "denim": denim.build,
}
PRESETS = tuple(BUILDERS)


def register_builder(name, build):
    """Add a material builder under `name` beside the presets (not listed in PRESETS), so that a
    benchmark can render a material of its own with the same renderer (bench/between's
    independently made basket weave, issue 14); its exact value is then known anywhere too."""
    if name in PRESETS:
        raise ValueError(f"{name!r} is a preset; a registered material needs a name of its own")
    BUILDERS[name] = build


def sample_material(name, grid, seed):
    """The preset sampled on a grid × grid lattice, deterministic by seed."""
    coords = np.arange(grid) / grid
    x, y = np.meshgrid(coords, coords)  # x varies along columns, y along rows
    return BUILDERS[name](np.random.default_rng(seed), x, y)
