"""Uncertainties of fitted exponents: the block bootstrap against a Monte Carlo of
correlated series, and the systematic part against the choices it lists."""

import numpy as np
from scipy.stats import linregress

from granchain.analysis.uncertainty import (
    Uncertain,
    block_bootstrap_slope,
    integrated_autocorrelation_time,
    resampled_slopes,
    systematic,
)


def ar1(rng, n, phi, sigma=1.0):
    e = rng.normal(0.0, sigma, n)
    x = np.empty(n)
    x[0] = e[0] / np.sqrt(1 - phi**2)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def test_the_autocorrelation_time_of_an_ar1_series():
    # tau = (1 + phi) / (1 - phi) for AR(1): 19 at phi = 0.9
    rng = np.random.default_rng(1)
    taus = [integrated_autocorrelation_time(ar1(rng, 20000, 0.9)) for _ in range(5)]
    assert abs(np.mean(taus) - 19.0) < 2.5, taus
    assert abs(integrated_autocorrelation_time(rng.normal(size=20000)) - 1.0) < 0.1


def test_the_block_bootstrap_matches_the_true_scatter_of_a_correlated_slope():
    # the slope's scatter over independent realisations is the truth; least squares
    # understates it several times over for phi = 0.95, the block bootstrap does not
    rng = np.random.default_rng(7)
    n, phi = 2000, 0.95
    x = np.linspace(0.0, 1.0, n)
    slopes, boot, ols = [], [], []
    for _ in range(60):
        y = 0.3 * x + 0.01 * ar1(rng, n, phi)
        fit = linregress(x, y)
        slopes.append(fit.slope)
        ols.append(fit.stderr)
        boot.append(block_bootstrap_slope(x, y, n_boot=400, seed=int(rng.integers(1e9)))[0])
    truth = np.std(slopes, ddof=1)
    assert np.mean(ols) < 0.4 * truth  # why a least-squares error is no uncertainty
    assert 0.6 < np.mean(boot) / truth < 1.4, (np.mean(boot), truth)


def explicit_resampled_slopes(x, y, starts, block):
    # every resample written out point by point, then fitted: the prefix sums' oracle
    n = x.size
    idx = (starts[:, :, None] + np.arange(block)).reshape(starts.shape[0], -1)[:, :n]
    return np.array([linregress(x[i], y[i]).slope for i in idx])


def test_resampled_slopes_from_prefix_sums_equal_the_resamples_fitted_one_by_one():
    rng = np.random.default_rng(3)
    for n, block in ((1000, 37), (1000, 40), (257, 1), (64, 16), (5, 4)):
        x = np.log(np.linspace(1.0, 30.0, n)) - 7.0  # like log t: far from zero
        y = -0.17 * x + 0.05 * ar1(rng, n, 0.9)
        starts = rng.integers(0, n - block + 1, size=(50, -(-n // block)))
        fast = resampled_slopes(x, y, starts, block)
        slow = explicit_resampled_slopes(x, y, starts, block)
        assert fast.shape == slow.shape
        np.testing.assert_allclose(fast, slow, rtol=1e-10, atol=0)


def test_a_resample_of_one_repeated_point_is_left_out():
    x, y = np.arange(4.0), np.array([0.0, 1.0, 0.0, 1.0])
    starts = np.array([[2, 2, 2, 2], [0, 1, 2, 3]])
    np.testing.assert_allclose(resampled_slopes(x, y, starts, 1), [0.2])


def test_sys_covers_every_listed_choice():
    choices = {"window start": 0.168, "integrator": 0.1662, "dt": float("nan")}
    u = Uncertain(0.1670, 0.0, systematic(0.1670, choices), choices)
    assert all(abs(v - u.value) <= u.sys for v in choices.values() if np.isfinite(v))
    assert u.sys == abs(0.168 - 0.1670) and systematic(1.0, {}) == 0.0
