"""A per-texel height field estimated from a BTF by registering each view's images to the top
view (issue 14, "a height field estimated from the BTF"; after the heightfield reconstruction of
Ruiters and Klein 2009 and the view-dependent displacement of Wang et al. 2003).

A view wo sees, at reference-plane texel s − h(s)·t(wo), the surface point s (t(wo) = (wo.x/wo.z,
wo.y/wo.z) texels per texel of height), so with the right h every view's image resampled at
s − h(s)·t matches the top view's. Per view one grey image (RGB and the lights within 60° of the
normal averaged). h minimises

    E(h) = Σ_v w_v · mean_s (Ĩ_v(s − h(s)·t_v) − Ĩ_ref(s − h(s)·t_ref))² + λ·mean_s |∇h(s)|²
           + μ·mean_s h(s)²

where Ĩ is a warped image normalised to zero mean and unit std over the texels (shading changes
with the view, and an unnormalised warp could lower E by blurring rather than aligning) and the
small μ (ANCHOR) keeps h near 0 wherever the views leave it free.

by Gauss–Newton: the data term's Hessian is diagonal (h(s) moves only texel s's samples), the
prior a periodic 5-point Laplacian, so each step is one sparse SPD solve (scipy.sparse). Coarse
to fine over a 2 × 2 box pyramid (heights halve per level in texel units), a few steps a level,
each step backtracked until E falls. A registration that does not bring the data term below
REGISTER_RATIO of its value at h = 0 is refused: the height is 0 and `reason` says why.
"""

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from spmm.core.rectify import sample_wrap
from spmm.errors import SPMMError

LIGHT_CONE_DEG = 60.0  # lights averaged into the grey image: within this angle of the normal
GRAZING_POWER = 2.0  # view weight wo.z**GRAZING_POWER: grazing images are the most distorted
COARSEST_SIDE = 8  # the pyramid stops before a side would fall below this many texels
ITERATIONS_PER_LEVEL = 6  # Gauss–Newton steps per pyramid level
BACKTRACKS = 4  # step halvings tried before a level gives up on a step
DEFAULT_SMOOTHNESS = 0.05  # λ: weight of mean |∇h|² against the mean squared grey residual
# μ of a weak pull of h toward the reference plane, μ·mean h²: where the views leave h free (a
# stripe pattern along a stripe, a periodic texture shifted by whole periods) h stays near 0
# rather than drifting, and the Gauss–Newton system is positive definite.
ANCHOR = 1e-3
# The registration is accepted only if it brings the data term below this fraction of its value
# at h = 0. Measured (docs/parallax.md): independent noise views 0.96–0.98, the synthetic
# parallax BTF of the tests 0.01, the procedural presets 0.1–0.5 at 32² and 128²; leather at 32²
# (0.4 texels of relief) 0.94, refused.
REGISTER_RATIO = 0.9
AGREE_ALREADY = 1e-3  # a data term below this at h = 0: the views agree, nothing to register
MIN_STD = 1e-6  # a view whose grey image varies less than this (relative) carries no texture
BLOCK_BYTES = 32 << 20  # rows read at a time from a (possibly memory-mapped) BTF


@dataclass(frozen=True)
class HeightEstimate:
    """height: (H, W) float32 ≥ 0 in level-0 texel widths (all 0 when not registered).
    registered: whether the views registered (else height is 0 and reason says why).
    reason: one sentence on the outcome. error_flat / error_registered: the weighted mean
    squared difference of the normalised grey views from the reference at h = 0 and at the
    estimate (units of the per-view variance). seconds: wall time. iterations: Gauss–Newton
    steps taken over all levels. offset: the minimum subtracted to make the height ≥ 0."""

    height: np.ndarray
    registered: bool
    reason: str
    error_flat: float
    error_registered: float
    seconds: float
    iterations: int
    offset: float = 0.0


# -- input ----------------------------------------------------------------------------------


def check_btf(btf):
    """(abrdf, lights (L, 3), views (V, 3)) or SPMMError naming what is misshapen."""
    abrdf = getattr(btf, "abrdf", None)
    if abrdf is None or not hasattr(abrdf, "shape"):
        raise SPMMError("estimate_height: btf has no abrdf array")
    if len(abrdf.shape) != 5 or abrdf.shape[-1] != 3:
        raise SPMMError(f"estimate_height: abrdf has shape {abrdf.shape}, expected (H, W, L, V, 3)")
    rows, cols, n_l, n_v, _ = abrdf.shape
    if min(rows, cols, n_l, n_v) < 1:
        raise SPMMError(
            f"estimate_height: abrdf has shape {abrdf.shape}; no texels, lights or views"
        )
    if np.dtype(abrdf.dtype).kind != "f":
        raise SPMMError(f"estimate_height: abrdf has dtype {abrdf.dtype}; expected floating point")
    lights = np.asarray(btf.light_dirs, dtype=np.float64)
    views = np.asarray(btf.view_dirs, dtype=np.float64)
    if lights.shape != (n_l, 3):
        raise SPMMError(
            f"estimate_height: light_dirs has shape {lights.shape}, expected ({n_l}, 3)"
        )
    if views.shape != (n_v, 3):
        raise SPMMError(f"estimate_height: view_dirs has shape {views.shape}, expected ({n_v}, 3)")
    if not (np.all(np.isfinite(lights)) and np.all(np.isfinite(views))):
        raise SPMMError("estimate_height: light_dirs and view_dirs must be finite")
    return abrdf, lights, views


def grey_views(abrdf, lights):
    """(V, H, W) float64: per view the mean over RGB and over the lights within LIGHT_CONE_DEG of
    the normal (all lights above the horizon if none is). Read in blocks of rows, so a
    memory-mapped BTF is never held whole; a texel with a non-finite value counts as 0."""
    rows, cols, n_l, n_v, _ = abrdf.shape
    cone = lights[:, 2] >= math.cos(math.radians(LIGHT_CONE_DEG))
    if not cone.any():
        cone = lights[:, 2] > 0
    if not cone.any():
        cone = np.ones(n_l, bool)
    chosen = np.flatnonzero(cone)
    grey = np.empty((n_v, rows, cols), np.float64)
    row_bytes = cols * n_l * n_v * 3 * np.dtype(abrdf.dtype).itemsize
    step = max(1, BLOCK_BYTES // max(row_bytes, 1))
    for r0 in range(0, rows, step):
        block = np.asarray(abrdf[r0 : r0 + step])[:, :, chosen]  # one copy, the file's dtype
        sums = block.sum(axis=2, dtype=np.float32).sum(axis=-1, dtype=np.float64)
        grey[:, r0 : r0 + step] = np.moveaxis(sums, -1, 0) / (3 * len(chosen))
    grey[~np.isfinite(grey)] = 0.0
    return grey


def normalise(grey):
    """Zero mean, unit std per view; views with (relatively) no variation come back flagged."""
    mean = grey.mean(axis=(1, 2), keepdims=True)
    centred = grey - mean
    std = np.sqrt((centred**2).mean(axis=(1, 2)))
    scale = np.maximum(np.abs(mean[:, 0, 0]), std)
    textured = std > MIN_STD * np.maximum(scale, 1e-30)
    textured &= std > 1e-30
    safe = np.where(textured, std, 1.0)
    return centred / safe[:, None, None], textured


# -- the pyramid and the prior --------------------------------------------------------------


def level_count(rows, cols, levels):
    """Pyramid levels: halve while both sides stay even and at least COARSEST_SIDE."""
    most = 1
    r, c = rows, cols
    while r % 2 == 0 and c % 2 == 0 and r // 2 >= COARSEST_SIDE and c // 2 >= COARSEST_SIDE:
        r, c, most = r // 2, c // 2, most + 1
    if levels is None:
        return most
    if isinstance(levels, bool) or not isinstance(levels, int | np.integer) or levels < 1:
        raise SPMMError(f"estimate_height: levels must be an integer >= 1, got {levels!r}")
    return min(int(levels), most)


def box_down(images):
    """(…, H, W) → (…, H/2, W/2): the mean of each 2 × 2 block."""
    r, c = images.shape[-2:]
    blocks = images.reshape((*images.shape[:-2], r // 2, 2, c // 2, 2))
    return blocks.mean(axis=(-3, -1))


def upsample_height(h, shape):
    """A coarse height (h, w) to the next level (2h, 2w): bilinear between coarse texel centres
    (wrap), doubled, since heights are in the level's texel widths."""
    rows, cols = shape
    fine_r = (np.arange(rows) + 0.5) / 2.0 - 0.5
    fine_c = (np.arange(cols) + 0.5) / 2.0 - 0.5
    rr, cc = np.meshgrid(fine_r, fine_c, indexing="ij")
    return 2.0 * sample_wrap(h, rr, cc)


def periodic_laplacian(rows, cols):
    """The (N, N) graph Laplacian of the periodic 4-neighbour grid (positive semi-definite):
    hᵀLh = Σ over neighbour pairs (h_a − h_b)², |∇h|² by forward differences."""
    n = rows * cols
    idx = np.arange(n).reshape(rows, cols)
    pairs = []
    if cols > 1:
        pairs.append((idx, np.roll(idx, -1, axis=1)))
    if rows > 1:
        pairs.append((idx, np.roll(idx, -1, axis=0)))
    lap = sp.csr_matrix((n, n))
    rows_k = np.r_[np.arange(n), np.arange(n)]
    values = np.r_[np.ones(n), -np.ones(n)]
    for a, b in pairs:
        # row k of diff is e_a − e_b for neighbour pair k, so diffᵀ·diff sums (h_a − h_b)²
        # (the two wrap pairs of a two-texel side coincide and count twice, harmlessly)
        diff = sp.csr_matrix((values, (rows_k, np.r_[a.ravel(), b.ravel()])), (n, n))
        lap = lap + diff.T @ diff
    return lap.tocsr()


# -- one level ------------------------------------------------------------------------------


class Level:
    """Images, gradients and view shifts of one pyramid level; evaluates E and its GN terms."""

    def __init__(self, images, shifts, weights, ref, smoothness):
        self.images = images  # (V, H, W)
        self.rows, self.cols = images.shape[1:]
        gy = 0.5 * (np.roll(images, -1, axis=1) - np.roll(images, 1, axis=1))
        gx = 0.5 * (np.roll(images, -1, axis=2) - np.roll(images, 1, axis=2))
        self.stack = np.stack([images, gx, gy], axis=-1)  # (V, H, W, 3) sampled together
        self.shifts = shifts  # (V, 2) texels (columns, rows) per texel of height
        self.weights = weights  # (V,) summing to 1, 0 for the reference and unusable views
        self.ref = ref
        self.smoothness = smoothness
        self.lap = periodic_laplacian(self.rows, self.cols)
        self.count = self.rows * self.cols
        self.grid_r, self.grid_c = np.indices((self.rows, self.cols), dtype=np.float64)

    def warped(self, h, v):
        """(value, d value / d h) of view v resampled at s − h(s)·t_v, normalised to zero mean
        and unit std over the texels (the normalisation held fixed in the derivative)."""
        tx, ty = self.shifts[v]
        s = sample_wrap(self.stack[v], self.grid_r - h * ty, self.grid_c - h * tx)
        value = s[..., 0]
        value = value - value.mean()
        std = math.sqrt(float(np.mean(value * value)))
        scale = 1.0 / std if std > 1e-12 else 0.0
        return value * scale, -(s[..., 1] * tx + s[..., 2] * ty) * scale

    def data(self, h, with_jacobian=False):
        """Weighted mean squared residual of the normalised warped views against the normalised
        warped reference (and the GN diagonal and gradient when asked). Normalising the warped
        image keeps a warp from lowering the residual by blurring or stretching a view (which
        lowers its variance) rather than by aligning it: for views that do not register
        (noise) the residual stays near 2 whatever h is. Unnormalised, a half-texel shift of
        white noise alone cuts its residual by 3/8, and the estimate drifts to whatever blurs
        most (measured: noise "registered" at 0.79 of the flat residual)."""
        ref, ref_d = self.warped(h, self.ref)
        total = 0.0
        diag = np.zeros_like(h)
        grad = np.zeros_like(h)
        for v in np.flatnonzero(self.weights):
            value, deriv = self.warped(h, v)
            r = value - ref
            total += self.weights[v] * float(np.mean(r * r))
            if with_jacobian:
                j = deriv - ref_d
                diag += self.weights[v] * j * j
                grad += self.weights[v] * j * r
        return (total, diag, grad) if with_jacobian else total

    def prior(self, h):
        flat = h.ravel()
        smooth_term = self.smoothness * float(flat @ (self.lap @ flat))
        return (smooth_term + ANCHOR * float(flat @ flat)) / self.count

    def objective(self, h):
        return self.data(h) + self.prior(h)

    def step(self, h):
        """One Gauss–Newton step with backtracking: (new h, its objective, accepted)."""
        current = self.objective(h)
        _, diag, grad = self.data(h, with_jacobian=True)
        # Normal equations of mean_s(·): both terms divided by the texel count alike, dropped.
        system = sp.diags(diag.ravel() + ANCHOR) + self.smoothness * self.lap
        rhs = -(grad.ravel() + self.smoothness * (self.lap @ h.ravel()) + ANCHOR * h.ravel())
        delta = spla.spsolve(system.tocsc(), rhs).reshape(h.shape)
        if not np.all(np.isfinite(delta)):
            return h, current, False
        scale = 1.0
        for _ in range(BACKTRACKS + 1):
            trial = h + scale * delta
            value = self.objective(trial)
            if np.isfinite(value) and value < current:
                return trial, value, True
            scale *= 0.5
        return h, current, False


# -- the estimate ---------------------------------------------------------------------------


def view_weights(views, textured, ref):
    """w_v ∝ wo.z**GRAZING_POWER for usable views (above the horizon, textured, not the
    reference), normalised to sum 1."""
    z = views[:, 2]
    usable = textured & (z > 1e-6)
    usable[ref] = False
    w = np.where(usable, np.clip(z, 0.0, 1.0) ** GRAZING_POWER, 0.0)
    total = w.sum()
    return w / total if total > 0 else w


def flat_result(shape, reason, error_flat, error_registered, started, iterations):
    return HeightEstimate(
        np.zeros(shape, np.float32),
        False,
        reason,
        float(error_flat),
        float(error_registered),
        time.perf_counter() - started,
        int(iterations),
    )


def estimate_height(btf, *, levels=None, smoothness=DEFAULT_SMOOTHNESS, progress=None):
    """HeightEstimate of btf (spmm.core.btf.BTF; abrdf may be a memory map): coarse to fine
    Gauss–Newton registration of the views to the view nearest the normal. levels: pyramid
    levels (default: down to COARSEST_SIDE texels). smoothness: λ ≥ 0. progress: optional
    callable(fraction in [0, 1]). Never raises for content (noise, constant images, NaN values):
    such input gives height 0 with registered False and a reason. Raises SPMMError for
    misshapen input."""
    started = time.perf_counter()
    abrdf, lights, views = check_btf(btf)
    if not isinstance(smoothness, int | float | np.floating) or isinstance(smoothness, bool):
        raise SPMMError(f"estimate_height: smoothness must be a number, got {smoothness!r}")
    if not (math.isfinite(smoothness) and smoothness >= 0):
        raise SPMMError(f"estimate_height: smoothness must be finite and >= 0, got {smoothness}")
    rows, cols = abrdf.shape[:2]
    count = level_count(rows, cols, levels)

    def report(fraction):
        if progress is not None:
            progress(min(1.0, max(0.0, float(fraction))))

    grey, textured = normalise(grey_views(abrdf, lights))
    report(0.1)
    above = views[:, 2] > 1e-6
    if not above.any():
        return flat_result((rows, cols), "no view above the horizon", 0, 0, started, 0)
    ref = int(np.argmax(np.where(above, views[:, 2], -np.inf)))
    if not textured[ref]:
        return flat_result(
            (rows, cols), "the top view's image is uniform: nothing to register", 0, 0, started, 0
        )
    weights = view_weights(views, textured, ref)
    if not weights.any():
        reason = "no other textured view above the horizon to register to the top view"
        return flat_result((rows, cols), reason, 0, 0, started, 0)
    z = np.where(above, views[:, 2], 1.0)
    shifts = np.stack([views[:, 0] / z, views[:, 1] / z], axis=1)

    pyramid = [grey]
    for _ in range(count - 1):
        pyramid.append(box_down(pyramid[-1]))
    finest = Level(pyramid[0], shifts, weights, ref, smoothness)
    error_flat = finest.data(np.zeros((rows, cols)))
    if error_flat < AGREE_ALREADY:
        reason = f"the views already agree at height 0 (residual {error_flat:.2g}): no parallax"
        return flat_result((rows, cols), reason, error_flat, error_flat, started, 0)

    h = np.zeros(pyramid[-1].shape[1:])
    iterations = 0
    total_steps = count * ITERATIONS_PER_LEVEL
    for k in range(count - 1, -1, -1):
        level = finest if k == 0 else Level(pyramid[k], shifts, weights, ref, smoothness)
        if h.shape != pyramid[k].shape[1:]:
            h = upsample_height(h, pyramid[k].shape[1:])
        for _ in range(ITERATIONS_PER_LEVEL):
            h, _, accepted = level.step(h)
            iterations += 1
            report(0.1 + 0.9 * iterations / total_steps)
            if not accepted:
                break
        iterations_done = (count - k) * ITERATIONS_PER_LEVEL
        if iterations < iterations_done:
            report(0.1 + 0.9 * iterations_done / total_steps)
    report(1.0)
    if not np.all(np.isfinite(h)):
        reason = "the registration diverged (non-finite heights)"
        return flat_result((rows, cols), reason, error_flat, error_flat, started, iterations)
    error_registered = finest.data(h)
    ratio = error_registered / error_flat
    if not ratio < REGISTER_RATIO:
        reason = (
            f"views do not register: residual {ratio:.2f} of the flat one "
            f"(needs < {REGISTER_RATIO:.2f})"
        )
        return flat_result((rows, cols), reason, error_flat, error_registered, started, iterations)
    offset = float(h.min())
    height = (h - offset).astype(np.float32)
    reason = (
        f"registered: residual {ratio:.2f} of the flat one, relief {float(height.max()):.2f} texels"
    )
    return HeightEstimate(
        height,
        True,
        reason,
        float(error_flat),
        float(error_registered),
        time.perf_counter() - started,
        iterations,
        offset,
    )
