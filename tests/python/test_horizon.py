"""The horizon map (issue 14, spmm.core.horizon): a flat field has no horizon, a box plateau seen
from the plain gives atan(hb/d), the vectorised map equals the conventions' definition computed
point by point, a cone seen from outside."""

import math

import numpy as np
import pytest

from spmm.core.horizon import horizon_map
from spmm.errors import SPMMError


def height_at(h, u, v):
    """The conventions' height_at, one point, written out."""
    rows, cols = h.shape
    gx, gy = (u % 1.0) * cols - 0.5, (v % 1.0) * rows - 0.5
    x0, y0 = math.floor(gx), math.floor(gy)
    fx, fy = gx - x0, gy - y0
    x0, y0, x1, y1 = x0 % cols, y0 % rows, (x0 + 1) % cols, (y0 + 1) % rows
    top = h[y0, x0] + fx * (h[y0, x1] - h[y0, x0])
    bottom = h[y1, x0] + fx * (h[y1, x1] - h[y1, x0])
    return top + fy * (bottom - top)


def horizon_point_by_point(h, sectors, distance):
    rows, cols = h.shape
    out = np.zeros((rows, cols, sectors))
    for i in range(rows):
        for j in range(cols):
            u, v = (j + 0.5) / cols, (i + 0.5) / rows
            for s in range(sectors):
                phi = 2 * math.pi * s / sectors
                best = 0.0
                for d in range(1, distance + 1):
                    other = height_at(h, u + d * math.cos(phi) / cols, v + d * math.sin(phi) / rows)
                    best = max(best, (other - h[i, j]) / d)
                out[i, j, s] = math.atan(best)
    return out


def test_flat_field_has_no_horizon():
    alpha = horizon_map(np.full((16, 12), 2.5))
    assert alpha.shape == (16, 12, 8) and alpha.dtype == np.float32
    assert np.array_equal(alpha, np.zeros_like(alpha))


def test_box_plateau_seen_from_the_plain_is_atan_of_height_over_distance():
    hb = 3.0
    h = np.zeros((40, 40))
    h[15:25, 20:30] = hb  # rows 15…24, columns 20…29
    alpha = horizon_map(h, max_distance=16)
    row = 20
    for j in range(6, 20):  # west of the plateau, facing +u (sector 0)
        assert alpha[row, j, 0] == pytest.approx(math.atan(hb / (20 - j)), abs=1e-6), j
        assert alpha[row, j, 4] == 0.0  # facing away: the plain only (within 16 texels)
    for j in range(30, 40):  # east of it, facing −u (sector 4)
        assert alpha[row, j, 4] == pytest.approx(math.atan(hb / (j - 29)), abs=1e-6), j
    for i in range(2, 15):  # south of it (smaller v), facing +v (sector 2)
        assert alpha[i, 25, 2] == pytest.approx(math.atan(hb / (15 - i)), abs=1e-6), i
    # On the plateau nothing is higher: no horizon in any sector.
    assert np.all(alpha[15:25, 20:30] == 0.0)
    # Diagonal sector 1 from the plateau's south-west corner region: between the bilinear edge's
    # bounds, atan(hb / (distance along the diagonal to the corner texel, ± one texel)).
    d = math.hypot(20 - 10, 15 - 5)  # from texel (5, 10) to the corner texel (15, 20)
    assert math.atan(hb / (d + 1)) <= alpha[5, 10, 1] <= math.atan(hb / (d - 1))


def test_the_vectorised_map_equals_the_definition_point_by_point():
    rng = np.random.default_rng(7)
    h = rng.random((9, 7)) * 3.0
    want = horizon_point_by_point(h, 8, 5)
    got = horizon_map(h, max_distance=5)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    # The default distance is min(64, max(W, H)) = 9 texels here; other sector counts work too.
    np.testing.assert_allclose(horizon_map(h), horizon_point_by_point(h, 8, 9), atol=1e-6)
    np.testing.assert_allclose(
        horizon_map(h, sectors=3, max_distance=4), horizon_point_by_point(h, 3, 4), atol=1e-6
    )


def test_a_cone_seen_from_outside_is_atan_of_apex_height_over_distance():
    # Toward the apex (an integer step along an axis) the ratio (h − h_s)/d grows up to the apex.
    rows = cols = 48
    i, j = np.indices((rows, cols))
    apex, slope = 6.0, 0.5
    h = np.maximum(0.0, apex - slope * np.hypot(i - 24, j - 24))
    alpha = horizon_map(h, max_distance=30)
    for rho in (13, 16, 20):  # outside the cone's 12-texel radius
        assert alpha[24, 24 - rho, 0] == pytest.approx(math.atan(apex / rho), abs=1e-6)
        assert alpha[24 + rho, 24, 6] == pytest.approx(math.atan(apex / rho), abs=1e-6)


def test_bad_height_fields_are_refused():
    with pytest.raises(SPMMError, match=r"height has shape \(4,\)"):
        horizon_map(np.zeros(4))
    with pytest.raises(SPMMError, match="non-finite"):
        horizon_map(np.array([[0.0, np.inf]]))
    with pytest.raises(SPMMError, match="max_distance must be >= 1"):
        horizon_map(np.zeros((4, 4)), max_distance=0)
    with pytest.raises(SPMMError, match="sectors must be an integer"):
        horizon_map(np.zeros((4, 4)), sectors=0)
