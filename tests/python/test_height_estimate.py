"""The height field estimated from a BTF (issue 14, spmm.core.height_estimate): a known height
recovered from the synthetic parallax BTF of tests/support/parallax_synthetic.py, noise and flat
materials refused with height 0 and a reason (never NaN, never an exception), bad shapes named."""

import numpy as np
import pytest
from parallax_synthetic import synthetic_btf

from spmm.core.btf import BTF
from spmm.core.directions import ubo2003_directions
from spmm.core.height_estimate import REGISTER_RATIO, estimate_height
from spmm.errors import SPMMError


@pytest.fixture(scope="module")
def synthetic():
    return synthetic_btf(32, relief=3.0)


def test_known_height_is_recovered_within_a_tenth_of_its_relief(synthetic):
    btf, truth, _ = synthetic
    calls = []
    est = estimate_height(btf, progress=calls.append)
    truth = truth - truth.min()
    assert est.registered, est.reason
    assert est.height.shape == (32, 32) and est.height.dtype == np.float32
    assert est.height.min() == 0.0 and np.all(np.isfinite(est.height))
    rms = float(np.sqrt(np.mean((est.height - truth) ** 2)))
    # Bound: RMS error < 0.3 texels, a tenth of the 3-texel relief (measured 0.063 texels; the
    # flat guess, height 0, is 1.60 texels off). docs/parallax.md lists the figures.
    assert rms < 0.3, rms
    assert float(np.sqrt(np.mean(truth**2))) > 1.0  # the flat guess fails the bound
    assert np.corrcoef(est.height.ravel(), truth.ravel())[0, 1] > 0.95
    assert est.error_registered < 0.2 * est.error_flat
    assert est.iterations > 0 and est.seconds > 0
    assert calls and calls == sorted(calls) and calls[-1] == 1.0 and 0 <= calls[0]


def test_noise_does_not_register_and_falls_back_to_height_zero():
    views = ubo2003_directions()
    rng = np.random.default_rng(11)
    abrdf = rng.random((32, 32, 3, len(views), 3), dtype=np.float32)
    est = estimate_height(BTF(abrdf, views[:3], views, {}))
    assert not est.registered
    assert np.array_equal(est.height, np.zeros((32, 32), np.float32))
    assert "views do not register" in est.reason
    assert np.isfinite(est.error_flat) and np.isfinite(est.error_registered)
    # Independent unit-variance views differ by about 2 variances, with or without registration.
    assert 1.8 < est.error_flat < 2.2
    assert est.error_registered / est.error_flat >= REGISTER_RATIO


def test_flat_material_and_uniform_and_non_finite_images_give_height_zero(synthetic):
    btf, _, _ = synthetic
    top = btf.abrdf[:, :, :, :1]  # the top view everywhere: the views agree at height 0
    flat = BTF(np.repeat(top, len(btf.view_dirs), axis=3), btf.light_dirs, btf.view_dirs, {})
    est = estimate_height(flat)
    assert not est.registered and "already agree" in est.reason and not est.height.any()
    uniform = BTF(np.ones_like(btf.abrdf), btf.light_dirs, btf.view_dirs, {})
    est = estimate_height(uniform)
    assert not est.registered and "uniform" in est.reason and not est.height.any()
    broken = btf.abrdf.copy()
    broken[::3, ::5] = np.nan
    broken[1, 1, 0, :, 0] = np.inf
    est = estimate_height(BTF(broken, btf.light_dirs, btf.view_dirs, {}))
    assert np.all(np.isfinite(est.height)) and np.isfinite(est.error_registered)


def test_a_memory_map_is_read_as_it_is(synthetic, tmp_path):
    btf, _, _ = synthetic
    mapped = np.lib.format.open_memmap(tmp_path / "btf.npy", "w+", np.float16, btf.abrdf.shape)
    mapped[:] = btf.abrdf
    mapped.flush()
    reread = np.load(tmp_path / "btf.npy", mmap_mode="r")
    est = estimate_height(BTF(reread, btf.light_dirs, btf.view_dirs, {}), levels=2)
    assert est.registered and np.all(np.isfinite(est.height))


def test_misshapen_input_is_refused_with_the_field_named():
    views = ubo2003_directions()[:4]
    good = np.zeros((8, 8, 2, 4, 3), np.float32)
    with pytest.raises(SPMMError, match=r"abrdf has shape \(8, 8, 2, 4\)"):
        estimate_height(BTF(good[..., 0], views[:2], views, {}))
    with pytest.raises(SPMMError, match=r"light_dirs has shape \(3, 3\), expected \(2, 3\)"):
        estimate_height(BTF(good, views[:3], views, {}))
    with pytest.raises(SPMMError, match=r"view_dirs has shape \(2, 3\), expected \(4, 3\)"):
        estimate_height(BTF(good, views[:2], views[:2], {}))
    with pytest.raises(SPMMError, match="dtype int32"):
        estimate_height(BTF(good.astype(np.int32), views[:2], views, {}))
    with pytest.raises(SPMMError, match="smoothness must be finite and >= 0"):
        estimate_height(BTF(good, views[:2], views, {}), smoothness=-1.0)
    with pytest.raises(SPMMError, match="levels must be an integer >= 1"):
        estimate_height(BTF(good, views[:2], views, {}), levels=0)
