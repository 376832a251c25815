"""Uncertainties of fitted exponents that mean something.

A least-squares standard error assumes independent residuals; the samples of A(t) and
L(t) are strongly autocorrelated (L steps by whole beads and stays for many samples), so
it understates the scatter of the slope by orders of magnitude. Two parts are reported
separately:

``stat``
    the standard deviation of the slope under a moving-block bootstrap of the fitted
    points: blocks of ``2 tau`` consecutive points, tau the integrated autocorrelation
    time of the residuals (summed until the autocorrelation first turns negative), so
    that the resampled series keep their correlation.
``sys``
    the largest change of the value under the analysis choices listed with it (fit
    window start and end, integrator, dt, width threshold), each choice's value kept in
    ``by_choice``: the stated ``sys`` covers the spread of those choices by definition,
    and their list says what it does not cover.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def integrated_autocorrelation_time(r) -> float:
    """The integrated autocorrelation time of a series.

    Args:
        r: the series (e.g. a fit's residuals), evenly sampled.

    Returns:
        tau = 1 + 2 sum_k rho_k over the lags before rho first turns negative
        [points].
    """
    r = np.asarray(r, dtype=np.float64) - np.mean(r)
    n = r.size
    var = float(np.dot(r, r))
    if n < 3 or var == 0.0:
        return 1.0
    spectrum = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n] / var
    negative = np.flatnonzero(acf[1:] < 0)
    last = int(negative[0]) if negative.size else n - 1
    return float(1.0 + 2.0 * np.sum(acf[1:last + 1]))


def block_bootstrap_slope(x, y, *, n_boot: int = 1000, block: int | None = None,
                          seed: int = 0) -> tuple[float, int]:
    """The spread of a least-squares slope under a moving-block bootstrap.

    Args:
        x: the abscissae (e.g. log t), in the order of time.
        y: the ordinates (e.g. log A).
        n_boot: the bootstrap resamples.
        block: the block length [points] (None: twice the integrated autocorrelation
            time of the fit's residuals, at most a quarter of the points).
        seed: the random generator's seed (the same seed, the same result).

    Returns:
        (the standard deviation of the slope over the resamples, the block length
        used [points]).

    Raises:
        ValueError: fewer than 4 points.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n = x.size
    if n < 4:
        raise ValueError("fewer than 4 points for a bootstrap of the slope")
    slope, intercept = np.polyfit(x, y, 1)
    if block is None:
        tau = integrated_autocorrelation_time(y - (slope * x + intercept))
        block = int(np.clip(np.ceil(2.0 * tau), 1, max(1, n // 4)))
    rng = np.random.default_rng(seed)
    n_blocks = -(-n // block)
    starts = rng.integers(0, n - block + 1, size=(n_boot, n_blocks))
    return float(np.std(resampled_slopes(x, y, starts, block), ddof=1)), block


def resampled_slopes(x, y, starts, block: int):
    """The least-squares slope of each moving-block resample, from prefix sums.

    Resample r joins the blocks of ``block`` points that begin at ``starts[r]``, the
    last one cut so that every resample has ``x.size`` points. Its sums of 1, x, y, x^2
    and x y are differences of cumulative sums, so a resample costs its number of
    blocks, not of points; x and y are centred first, which keeps those differences
    free of cancellation.

    Args:
        x: the abscissae.
        y: the ordinates.
        starts: each resample's block starts, shape (resamples, blocks).
        block: the block length [points].

    Returns:
        The slopes of the resamples whose x are not all equal.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    n = x.size
    xc, yc = x - x.mean(), y - y.mean()
    zero = np.zeros(1)
    sums = [np.concatenate([zero, np.cumsum(f)]) for f in (xc, yc, xc * xc, xc * yc)]
    lengths = np.full(starts.shape[1], block)
    lengths[-1] = n - block * (starts.shape[1] - 1)
    ends = starts + lengths
    sx, sy, sxx, sxy = ((c[ends] - c[starts]).sum(axis=1) for c in sums)
    vxx = sxx - sx * sx / n
    ok = vxx > 1e-12 * float(np.dot(xc, xc))
    return (sxy[ok] - sx[ok] * sy[ok] / n) / vxx[ok]


@dataclass(frozen=True)
class Uncertain:
    """A value with its statistical and systematic uncertainty (see the module)."""

    value: float
    stat: float
    sys: float
    by_choice: dict = field(default_factory=dict)
    block: int = 1
    n_points: int = 0

    def as_dict(self) -> dict:
        """The value as summary.json records it: ours, stat, sys, sys_by_choice, the
        bootstrap's block length and the points."""
        return {"ours": self.value, "stat": self.stat, "sys": self.sys,
                "sys_by_choice": dict(self.by_choice), "bootstrap_block_points": self.block,
                "n_points": self.n_points}


def systematic(value: float, by_choice: dict[str, float]) -> float:
    """The systematic part of an uncertainty: how far the analysis choices move a value.

    Args:
        value: the headline value.
        by_choice: each choice's name and the value it gives.

    Returns:
        The largest ``|choice - value|`` over the finite choices (0 without any).
    """
    shifts = [abs(v - value) for v in by_choice.values() if np.isfinite(v)]
    return float(max(shifts)) if shifts else 0.0


def exponent_stat(result, quantity: str, window=None) -> tuple[float, int, int]:
    """The block-bootstrap ``stat`` of alpha or beta (the slope of log y on log t).

    Args:
        result: a :class:`~granchain.Result` of the paper's kind.
        quantity: "alpha" (A ~ t^-alpha, on the envelope of A's maxima) or "beta"
            (L ~ t^beta, on every sample).
        window: (t_start, t_end) [s] of the fit (None: the default window).

    Returns:
        (stat, the block length [points], the number of points fitted).
    """
    from .fronts import exponent_points

    t, y = exponent_points(result, quantity, window)
    stat, block = block_bootstrap_slope(np.log(t), np.log(y))
    return stat, block, int(t.size)


def exponent_with_uncertainty(result, quantity: str, choices: dict[str, float],
                              window=None) -> Uncertain:
    """alpha or beta of a result with its statistical and systematic uncertainty.

    Args:
        result: a :class:`~granchain.Result` of the paper's kind.
        quantity: "alpha" (A ~ t^-alpha) or "beta" (L ~ t^beta).
        choices: each analysis choice's name and the value it gives (computed by the
            caller: another window, threshold, integrator or dt).
        window: (t_start, t_end) [s] of the fit (None: the default window).

    Returns:
        An :class:`Uncertain`: the value, its bootstrap ``stat``, the ``sys`` of
        ``choices`` (:func:`systematic`), the choices, the block length and the number
        of points.
    """
    from .fronts import amplitude_decay, width_growth

    if quantity == "alpha":
        value = -amplitude_decay(result, window).exponent
    else:
        value = width_growth(result, window).exponent
    stat, block, n = exponent_stat(result, quantity, window)
    return Uncertain(value, stat, systematic(value, choices), dict(choices), block, n)


def front_speed_with_uncertainty(result, choices: dict[str, float], window=None,
                                 series: str = "front_index") -> Uncertain:
    """The line-fit front speed with its statistical and systematic uncertainty.

    The front's position steps by whole beads and bends as the speed approaches its
    limit, so its residuals about a line stay correlated for a long time (about 1 ms on
    the paper's run): the bootstrap's ``stat`` says how well the line is determined, the
    ``sys`` of the choices how much the window (or an integrator, a dt) moves it.

    Args:
        result: a :class:`~granchain.Result` with ``series`` sampled.
        choices: each analysis choice's name and the speed it gives [m/s] (computed by
            the caller: another window, integrator or dt).
        window: (t_start, t_end) [s] of the fit (None: the default window).
        series: "front_index" (the fastest bead) or "front_centroid".

    Returns:
        An :class:`Uncertain` [m/s]: the speed of
        :func:`~granchain.analysis.fronts.front_speed_fit`, its block-bootstrap ``stat``
        and the ``sys`` of ``choices``.
    """
    from .fronts import front_positions, front_speed_fit

    value = front_speed_fit(result, window, series)[0]
    t, x = front_positions(result, window, series)
    stat, block = block_bootstrap_slope(t, x)
    return Uncertain(value, stat, systematic(value, choices), dict(choices), block, t.size)
