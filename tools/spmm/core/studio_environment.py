"""The project's studio environment (issue 15): an equirectangular HDR map that lights the viewer's
scenes when no other environment is given, made here so that it ships without a download.

A neutral photographic studio in the spirit of three's RoomEnvironment and model-viewer's
"neutral": a soft grey dome, brighter above than below (the floor at 0.2 of the top), a large
softbox overhead, a key softbox front-left-up (slightly warm), a weaker fill on the right and a
rim strip behind. Front is +z, where three's default camera stands looking down −z; left is −x.

Direction convention (three's equirectUv, src/renderers/shaders/ShaderChunk/common.glsl.js):
texel (c, r) of an (H, W) map, rows from the top, has polar angle θ = π (r + 0.5) / H from +y and
azimuth φ = 2π (c + 0.5) / W − π, direction (cos φ sin θ, cos θ, sin φ sin θ).

Every term is a smooth function of the direction, so the map is continuous across the horizon
and the φ = ±π seam, and its edges are soft over many texels at 1024 wide (no aliasing). The
whole map is scaled so that ∫ Y dω = π (Y: Rec. 709 luminance): a white Lambertian surface
facing up then reflects a radiance of about 0.6, mid-grey to white.
"""

import numpy as np

# Rec. 709 / sRGB primaries' luminance weights.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
TARGET_INTEGRAL = np.pi  # ∫ Y dω over the sphere, sr × radiance
MIN_WIDTH, MAX_WIDTH = 16, 8192  # as the viewer accepts (src/environment/parseEnvironment.js)

# The dome, relative radiance: floor (y = −1), walls (just above the horizon) and top (y = +1).
DOME_FLOOR, DOME_WALL, DOME_TOP = 0.2, 0.55, 1.0

# Softboxes: centre as (elevation, azimuth) in degrees — azimuth 0 toward +z (front), 90 toward
# +x (right) — half-width and half-height as angles in degrees seen from the centre, edge
# softness in degrees, relative radiance, and colour.
SOFTBOXES = {
    "overhead": ((90.0, 0.0), (32.0, 22.0), 6.0, 2.5, (1.0, 1.0, 1.0)),
    "key": ((35.0, -45.0), (13.0, 18.0), 3.0, 9.0, (1.0, 0.96, 0.9)),
    "fill": ((12.0, 70.0), (14.0, 16.0), 4.0, 2.5, (1.0, 1.0, 1.0)),
    "rim": ((25.0, 170.0), (22.0, 5.0), 2.0, 7.0, (1.0, 1.0, 1.0)),
}


def texel_directions(height, width):
    """(H, W, 3) unit directions of the texel centres, rows from the top (module docstring)."""
    theta = np.pi * (np.arange(height) + 0.5) / height
    phi = 2 * np.pi * (np.arange(width) + 0.5) / width - np.pi
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    return np.stack(
        [np.cos(phi)[None, :] * st, np.broadcast_to(ct, (height, width)), np.sin(phi)[None] * st],
        axis=-1,
    )


def solid_angles(height, width):
    """(H, 1) solid angle of each texel of a row: its band's exact area over W; sums to 4π."""
    edges = np.cos(np.pi * np.arange(height + 1) / height)
    return (2 * np.pi / width * (edges[:-1] - edges[1:]))[:, None]


def luminance_integral(rgb):
    """∫ Y dω of an (H, W, 3) equirectangular map (sr × radiance)."""
    rgb = np.asarray(rgb, np.float64)
    h, w, _ = rgb.shape
    return float(((rgb @ LUMINANCE) * solid_angles(h, w)).sum())


def _smoothstep(a, b, x):
    t = np.clip((x - a) / (b - a), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _dome(y):
    """Grey dome from the floor to the walls around the horizon, then up to the top."""
    walls = DOME_FLOOR + (DOME_WALL - DOME_FLOOR) * _smoothstep(-0.3, 0.15, y)
    return walls + (DOME_TOP - DOME_WALL) * _smoothstep(0.0, 1.0, y)


def _towards(elevation_deg, azimuth_deg):
    e, a = np.radians(elevation_deg), np.radians(azimuth_deg)
    return np.array([np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)])


def _softbox(dirs, centre_deg, half_deg, soft_deg, level):
    """A flat rectangle seen from the centre of the dome: gnomonic coordinates about its centre
    (straight edges), a smoothstep over ± the softness at each edge, a little brighter in the
    middle as diffused softboxes are."""
    centre = _towards(*centre_deg)
    hint = np.array([0.0, 0.0, 1.0]) if abs(centre[1]) > 0.99 else np.array([0.0, 1.0, 0.0])
    across = np.cross(hint, centre)
    across /= np.linalg.norm(across)
    up = np.cross(centre, across)
    t = dirs @ centre
    ahead = t > 0.05  # the box spans under 45° from its centre: nothing this far off-axis
    safe = np.where(ahead, t, 1.0)
    x, y = (dirs @ across) / safe, (dirs @ up) / safe
    mask = np.ones_like(t)
    for coord, half in ((x, half_deg[0]), (y, half_deg[1])):
        lo, hi = np.tan(np.radians(half - soft_deg)), np.tan(np.radians(half + soft_deg))
        mask *= 1 - _smoothstep(lo, hi, np.abs(coord))
    r2 = (x / np.tan(np.radians(half_deg[0]))) ** 2 + (y / np.tan(np.radians(half_deg[1]))) ** 2
    return np.where(ahead, mask * level * (1 - 0.15 * np.clip(r2, 0, 1)), 0.0)


def studio_environment(width=1024):
    """The studio environment: float32 (width / 2, width, 3) linear RGB, rows from the top, ∫ Y dω
    = π. Deterministic (no randomness; the same bytes for the same width)."""
    if not isinstance(width, int | np.integer) or width % 2 or not MIN_WIDTH <= width <= MAX_WIDTH:
        raise ValueError(f"width {width!r}: expected an even integer in {MIN_WIDTH}…{MAX_WIDTH}")
    height = width // 2
    dirs = texel_directions(height, width)
    rgb = np.repeat(_dome(dirs[..., 1])[..., None], 3, axis=-1)
    for centre, half, soft, level, colour in SOFTBOXES.values():
        rgb += _softbox(dirs, centre, half, soft, level)[..., None] * np.array(colour)
    rgb *= TARGET_INTEGRAL / luminance_integral(rgb)
    return rgb.astype(np.float32)
