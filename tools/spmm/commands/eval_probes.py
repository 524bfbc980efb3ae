"""`spmm eval MATERIAL PROBES`: the numpy reference at probes (the shader tests' oracle)."""

import json
import math
import sys
from pathlib import Path

import numpy as np

from spmm.errors import SPMMError


def add_parser(sub):
    p = sub.add_parser(
        "eval",
        help="evaluate a packed material at probes (the numpy reference)",
        description="Evaluate a packed material as the shader does (spmm.core.evaluate) at "
        'probes, JSON {"probes": [{"uv": [u, v], "wi": [x, y, z], "wo": [x, y, z]}, ...], '
        '"knobs": {"max_lobes": M, "residual": "none|mean|lpca", "lpca_components": K}} '
        '(knobs optional); prints {"values": [[r, g, b], ...]}. The texture filter (issue 13, '
        'docs/architecture.md "Texel selection") is the document\'s "filter": "nearest" (the '
        'default: the level-0 texel under uv), "bilinear" (the four level-0 texels around uv, '
        'each shaded, blended), or "stochastic": the mean over "samples" (default 1) samples '
        's = 0, 1, … of the texel select_texel picks from the probe\'s uv derivatives "dx", '
        '"dy" (per screen pixel; default [0, 0]) with the random numbers of its "pixel" [x, y] '
        '(default [0, 0]) and sample s, over the prefiltered pyramid unless "pyramid" is false: '
        "what the viewer's accumulation converges to at that pixel, without the jitter.",
    )
    p.add_argument("material", help="packed material folder")
    p.add_argument("probes", help="probes JSON file")
    p.set_defaults(run=run)


def _check_probes(uv, wi, wo, where):
    """uv (N, 2) finite; wi, wo (N, 3) unit vectors (below the horizon allowed: the value is 0)."""
    from spmm.core.array_checks import check_finite, check_shape, unit_vectors

    if not (uv.size or wi.size or wo.size):  # no probes: no values
        return np.zeros((0, 2)), np.zeros((0, 3)), np.zeros((0, 3))
    check_shape(uv, (None, 2), where, "probes/*/uv", "[u, v] per probe")
    check_finite(uv, where, "probes/*/uv")
    wi = unit_vectors(wi, where, "probes/*/wi", above_horizon=False)
    wo = unit_vectors(wo, where, "probes/*/wo", above_horizon=False)
    if not len(wi) == len(wo) == len(uv):
        raise SPMMError(f"{where}: every probe needs uv [u, v], wi and wo [x, y, z]")
    return uv, wi, wo


def _check_knobs(knobs, where):
    """The knobs object, its values checked (spmm.core.evaluate.Knobs names them)."""
    from spmm.core.spmm_model import FAMILY_NAMES

    def bad(field, expected):
        value = json.dumps(knobs[field])
        return SPMMError(f"{where}: field knobs/{field} is {value}; expected {expected}")

    if not isinstance(knobs, dict):
        raise SPMMError(f"{where}: field knobs is not an object")
    for field in ("max_lobes", "lpca_components"):
        value = knobs.get(field, 0)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise bad(field, "an integer ≥ 0")
    if knobs.get("residual", "lpca") not in ("none", "mean", "lpca"):
        raise bad("residual", '"none", "mean" or "lpca"')
    for field, positive in (("roughness_scale", True), ("residual_strength", False)):
        value = knobs.get(field, 1.0)
        finite = isinstance(value, int | float) and math.isfinite(value)
        if not finite or isinstance(value, bool) or (positive and value <= 0):
            raise bad(field, "a finite number" + (" > 0" if positive else ""))
    tint = knobs.get("tint", [1, 1, 1])
    if not (
        isinstance(tint, list)
        and len(tint) == 3
        and all(isinstance(t, int | float) and math.isfinite(t) for t in tint)
    ):
        raise bad("tint", "[r, g, b], three finite numbers")
    families = knobs.get("families")
    if families is not None and not (
        isinstance(families, list) and all(f in FAMILY_NAMES for f in families)
    ):
        raise bad("families", f"a list of family names ({', '.join(FAMILY_NAMES)})")
    steps = knobs.get("parallax_steps")
    if steps is not None and (not isinstance(steps, int) or isinstance(steps, bool)):
        raise bad("parallax_steps", "an integer 0 … 64, or null for the material's own")
    if steps is not None and not 0 <= steps <= 64:
        raise bad("parallax_steps", "an integer 0 … 64, or null for the material's own")
    if knobs.get("shadowing") not in (None, True, False):
        raise bad("shadowing", "true, false or null")
    return knobs


FILTERS = ("nearest", "stochastic", "bilinear")  # the scene knob filter's values


def _check_filter(doc, probes, where):
    """(filter, samples, pyramid, dx, dy, pixel) of a probes document, each checked and named."""
    from spmm.constants import CONSTANTS

    most = CONSTANTS["sampling"]["maxSamples"]
    name = doc.get("filter", "nearest")
    if name not in FILTERS:
        raise SPMMError(f"{where}: field filter is {json.dumps(name)}; expected one of {FILTERS}")
    samples = doc.get("samples", 1)
    if not isinstance(samples, int) or isinstance(samples, bool) or not 1 <= samples <= most:
        raise SPMMError(f"{where}: field samples is {json.dumps(samples)}; expected 1 … {most}")
    pyramid = doc.get("pyramid", True)
    if not isinstance(pyramid, bool):
        raise SPMMError(f"{where}: field pyramid is {json.dumps(pyramid)}; expected true or false")

    def column(field, default):
        """Two numbers a probe; infinities and NaN allowed (the shader's special cases)."""
        try:
            values = np.array([p.get(field, default) for p in probes], np.float64)
        except (TypeError, ValueError):
            values = np.zeros((0,))
        if values.shape != (len(probes), 2):
            raise SPMMError(f"{where}: field probes/*/{field} must be two numbers a probe")
        return values

    pixel = column("pixel", [0, 0])
    whole = np.isfinite(pixel) & (pixel == np.floor(pixel))
    if not np.all(whole) or np.any(pixel < 0) or np.any(pixel >= 2**24):
        raise SPMMError(f"{where}: field probes/*/pixel must be two integers in [0, 2^24)")
    return name, samples, pyramid, column("dx", [0, 0]), column("dy", [0, 0]), pixel


def filtered_values(data, uv, wi, wo, knobs, name, samples=1, pyramid=True, dx=0, dy=0, pixel=0):
    """Radiance (N, 3) at the probes under the filter `name` (FILTERS): the shader's texel choice
    (spmm.core.texel_select) and its shading (spmm.core.evaluate), averaged over the samples."""
    from spmm.core.evaluate import (
        relief_uv,
        relief_visibility,
        reprojecting,
        spmm_light,
        spmm_prepare_texel,
    )
    from spmm.core.random import spmm_random
    from spmm.core.texel_select import SelectionData, bilinear_texels, select_texel

    def shade(texel):
        return spmm_light(data, spmm_prepare_texel(data, texel, wo, knobs), wi, knobs) * vis

    if name == "nearest":
        from spmm.core.evaluate import evaluate_spmm

        return evaluate_spmm(data, uv, wi, wo, knobs)
    if reprojecting(data, knobs):
        return _reprojected(data, uv, wi, wo, knobs, name, samples, pyramid, dx, dy, pixel)
    # Relief (issue 14): every filter reads at the marched uv; the pixel's surface point
    # decides the shadow, the same for the four texels of the bilinear filter.
    uv = relief_uv(data, uv, wo, knobs)
    vis = relief_visibility(data, uv, wi, knobs)[..., None]
    selection = SelectionData.of(data.material)
    if name == "bilinear":
        texels, weights = bilinear_texels(selection, uv)
        return sum(weights[:, j, None] * shade(texels[:, j]) for j in range(4))
    if not pyramid:
        selection = SelectionData(selection.levels[:1])
    pixel = np.asarray(pixel, np.int64)
    total = np.zeros((len(uv), 3))
    for s in range(samples):
        total += shade(select_texel(selection, uv, dx, dy, spmm_random(pixel, s)))
    return total / samples


def _reprojected(data, uv, wi, wo, knobs, name, samples, pyramid, dx, dy, pixel):
    """filtered_values of relief method reprojection: the filter's texel choice at each view
    vertex's point (spmm.core.evaluate.reprojected_shade), the same random numbers for all three."""
    from spmm.core.evaluate import reprojected_shade
    from spmm.core.random import spmm_random
    from spmm.core.texel_select import SelectionData, bilinear_texels, select_texel

    selection = SelectionData.of(data.material)
    lights = [(wi, (1, 1, 1))]
    if name == "bilinear":

        def choose(p):
            texels, weights = bilinear_texels(selection, p)
            return [(texels[:, j], weights[:, j]) for j in range(4)]

        return reprojected_shade(data, choose, uv, wo, lights, knobs)
    if not pyramid:
        selection = SelectionData(selection.levels[:1])
    pixel = np.asarray(pixel, np.int64)
    one = np.ones(len(uv))
    total = np.zeros((len(uv), 3))
    for s in range(samples):
        xi = spmm_random(pixel, s)
        total += reprojected_shade(
            data,
            lambda p, xi=xi: [(select_texel(selection, p, dx, dy, xi), one)],
            uv,
            wo,
            lights,
            knobs,
        )
    return total / samples


def run(args):
    from spmm.core.evaluate import Knobs
    from spmm.io.packed_reader import load_packed

    data, _ = load_packed(args.material)
    try:
        doc = json.loads(Path(args.probes).read_text("utf-8"))
        probes = doc["probes"]
        uv = np.array([p["uv"] for p in probes], np.float64)
        wi = np.array([p["wi"] for p in probes], np.float64)
        wo = np.array([p["wo"] for p in probes], np.float64)
        knobs = Knobs(**_check_knobs(doc.get("knobs", {}), args.probes))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise SPMMError(
            f"{args.probes}: expected {{'probes': [{{uv, wi, wo}}, …], 'knobs': {{…}}}} ({e})"
        ) from None
    uv, wi, wo = _check_probes(uv, wi, wo, args.probes)
    name, samples, pyramid, dx, dy, pixel = _check_filter(doc, probes, args.probes)
    values = filtered_values(data, uv, wi, wo, knobs, name, samples, pyramid, dx, dy, pixel)
    json.dump({"values": np.asarray(values).reshape(-1, 3).tolist()}, sys.stdout)
    print()
