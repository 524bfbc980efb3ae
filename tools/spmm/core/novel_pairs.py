"""(light, view) pairs away from the measured ones, for scoring a model where no sample was taken
(issue 14, "the fit report gets a truth column").

Three categories, as in issue 14's table: interior pairs inside the Bonn sets' 75° edge, pairs
with one direction beyond it, and pairs near the mirror configuration, where specular peaks
sit and where a table interpolated between measured directions blurs them most.
"""

import numpy as np

BEYOND_MAX_THETA = 88.0  # degrees: beyond the measured edge, short of the horizon
MIRROR_VIEW_THETA = 70.0  # degrees: the view of a near-mirror pair
MIRROR_TURN = 3.0  # degrees: how far the light may turn away from the exact mirror direction


def uniform_cap(rng, n, theta_min, theta_max):
    """n unit vectors (n, 3) uniform in solid angle with θ in [theta_min, theta_max] degrees
    (cos θ uniform between the bounds' cosines), random azimuths."""
    c_hi, c_lo = np.cos(np.radians(theta_min)), np.cos(np.radians(theta_max))
    cos_t = c_lo + (c_hi - c_lo) * rng.random(n)  # θ in (theta_min, theta_max]
    phi = 2 * np.pi * rng.random(n)
    sin_t = np.sqrt(np.maximum(1 - cos_t * cos_t, 0))
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=-1)


def turn(rng, w, max_degrees):
    """Unit vectors w (n, 3) each turned by a random angle in [0, max_degrees] about a random
    axis perpendicular to it."""
    helper = np.where(np.abs(w[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    a = np.cross(w, helper)
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = np.cross(w, a)
    phi = 2 * np.pi * rng.random(len(w))
    axis = np.cos(phi)[:, None] * a + np.sin(phi)[:, None] * b  # ⟂ w
    angle = np.radians(max_degrees) * rng.random(len(w))
    return np.cos(angle)[:, None] * w + np.sin(angle)[:, None] * axis


def theta_degrees(w):
    """Polar angle θ (…) in degrees of unit vectors w (…, 3)."""
    return np.degrees(np.arccos(np.clip(np.asarray(w)[..., 2], -1.0, 1.0)))


def novel_pairs(seed=0, interior=200, beyond=50, mirror=30, max_theta=75.0):
    """{"interior", "beyond_75", "near_mirror"} → (wi (N, 3), wo (N, 3)) float64 unit vectors.

    interior: light and view uniform in solid angle with θ ≤ max_theta (the Bonn sets' edge);
    beyond_75: alternately the light (even rows) and the view (odd rows) with θ in
    (max_theta, 88°], the other interior; near_mirror: the view with θ ≤ 70°, the light its
    mirror about the normal turned by up to 3° (so θ ≤ 73° ≤ max_theta). Reproducible per seed.
    """
    if not MIRROR_VIEW_THETA + MIRROR_TURN <= max_theta < BEYOND_MAX_THETA:
        raise ValueError(
            f"max_theta: {max_theta}° must lie in [{MIRROR_VIEW_THETA + MIRROR_TURN}°, "
            f"{BEYOND_MAX_THETA}°) (near-mirror lights reach 73°, beyond-edge pairs 88°)"
        )
    rng = np.random.default_rng(seed)
    light = uniform_cap(rng, interior, 0, max_theta)
    out = {"interior": (light, uniform_cap(rng, interior, 0, max_theta))}

    # cos θ = cos 88° + u (cos 75° − cos 88°) with u in [0, 1): θ in (75°, 88°].
    edge = uniform_cap(rng, beyond, max_theta, BEYOND_MAX_THETA)
    inner = uniform_cap(rng, beyond, 0, max_theta)
    light_beyond = (np.arange(beyond) % 2 == 0)[:, None]
    out["beyond_75"] = (np.where(light_beyond, edge, inner), np.where(light_beyond, inner, edge))

    wo = uniform_cap(rng, mirror, 0, MIRROR_VIEW_THETA)
    wi = turn(rng, wo * [-1.0, -1.0, 1.0], MIRROR_TURN)
    out["near_mirror"] = (wi, wo)
    return {k: (unit(wi), unit(wo)) for k, (wi, wo) in out.items()}


def unit(w):
    return w / np.linalg.norm(w, axis=-1, keepdims=True)
