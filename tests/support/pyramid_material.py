"""A small material with a prefiltered pyramid, for the GPU probe tests of level-aware evaluation
(tests/e2e/texelSelect.test.js) and the loader's unit tests: four levels (8 × 8, 4 × 4, 2 × 2,
1 × 1) of known random SPMMs (spmm.core.model_sampling), packed by the tool's own writer into the
atlases of docs/format.md. The levels are not filters of each other: each has its own clusters,
lobes and LPCA components (fewer a level, as a fitted pyramid has), so a shader that reads the
wrong level, the wrong residual layers or the wrong lobe indices gives different values.

usage: pyramid_material.py OUT [--container ktx2|png]
"""

import sys

from spmm.core.directions import ubo2003_directions
from spmm.core.model_sampling import random_spmm_model
from spmm.io.packed_writer import pack

# (size, clusters, lobes per cluster, max lobes, LPCA components) of each level.
LEVELS = ((8, 3, 5, 4, 3), (4, 2, 3, 3, 2), (2, 2, 2, 2, 1), (1, 1, 2, 1, 0))


def pyramid_models(light_dirs, view_dirs, seed=11):
    """The SPMMModel of each level, level 0 first."""
    return [
        random_spmm_model(
            size,
            light_dirs,
            view_dirs,
            clusters=clusters,
            lobes_per_cluster=lobes,
            max_lobes=max_lobes,
            lpca=k,
            seed=seed + level,
        )
        for level, (size, clusters, lobes, max_lobes, k) in enumerate(LEVELS)
    ]


def write_pyramid_material(out, container="ktx2"):
    """Packs the pyramid into folder `out`; returns the manifest."""
    d = ubo2003_directions()
    models = pyramid_models(d, d)
    return pack(models[0], {}, out, "pyramid", (4.0, 4.0), container=container, levels=models[1:])


if __name__ == "__main__":
    container = sys.argv[3] if sys.argv[2:3] == ["--container"] else "ktx2"
    write_pyramid_material(sys.argv[1], container)
