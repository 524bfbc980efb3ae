"""The fit report's "novel" section (issue 14): for a procedural input, whose exact value is known
at every direction, the model as rendered (with its relief, if any) against the exact values at
novel pairs (spmm.core.novel_pairs: 200 inside 75°, 50 beyond, 30 near mirror), beside the raw
BTF's own 9-weight interpolation and the nearest measured pair, at every texel centre."""

import numpy as np

from spmm.errors import SPMMError


def novel_report(btf, model, relief, seed=0):
    """novel_scores' dict (spmm.core.truth_scores), or {"skipped": reason} for an input whose
    exact values are unknown (not procedural, or a material this tool cannot render)."""
    from spmm.core.baselines import nearest_pair, raw_interpolation
    from spmm.core.novel_pairs import novel_pairs
    from spmm.core.observed_scores import rendered_values
    from spmm.core.truth_scores import novel_scores, procedural_exact

    if btf.meta.get("generator") != "procedural":
        return {"skipped": "exact values exist only for procedural inputs (spmm synth presets)"}
    try:
        exact = procedural_exact(btf.meta)
    except SPMMError as error:
        return {"skipped": str(error)}
    texels = np.arange(btf.size[0] * btf.size[1])
    args = (btf.abrdf, btf.light_dirs, btf.view_dirs)
    predictors = {
        "spmm": lambda wi, wo: rendered_values(model, relief, texels, btf.size, wi, wo),
        "raw_interpolation": lambda wi, wo: raw_interpolation(*args, wi, wo, texels),
        "nearest_pair": lambda wi, wo: nearest_pair(*args, wi, wo, texels),
    }
    return novel_scores(exact, predictors, novel_pairs(seed=seed), float(np.max(btf.abrdf)))
