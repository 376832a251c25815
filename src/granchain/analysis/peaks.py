"""Secondary peaks behind the front (the paper's section 4.2).

A peak is a run of consecutive beads moving forward (v > 0) behind the front; its
amplitude is the largest velocity in it, its position the bead of that velocity, its
width the number of beads in the run. Runs whose amplitude is below
``min_fraction`` x the front amplitude are not counted (single-bead jitter).

A peak is *resolved* when a second, independent run (a smaller dt, or another
integrator) has a peak at the same bead within ``position_tol`` beads and with the same
amplitude within ``amplitude_tol`` (relative).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_FRACTION = 1e-2
POSITION_TOL = 1  # beads
AMPLITUDE_TOL = 0.02  # relative


@dataclass(frozen=True)
class Peak:
    """A run of beads moving forward, at its fastest bead."""

    index: int  # bead of the largest velocity
    position: float  # its rest position x_i0 [m]
    amplitude: float  # [m/s]
    first: int  # first and last bead of the run
    last: int

    @property
    def width(self) -> int:
        """The beads in the run."""
        return self.last - self.first + 1


def forward_runs(v):
    """The maximal runs of beads moving forward.

    Args:
        v: the beads' velocities [m/s].

    Returns:
        (first, last) bead of every maximal run with v > 0, in order along the chain.
    """
    pos = np.concatenate(([0], (np.asarray(v) > 0).astype(np.int8), [0]))
    edges = np.flatnonzero(np.diff(pos))
    return list(zip(edges[::2], edges[1::2] - 1, strict=True))


def find_peaks_behind_front(v, x0, min_fraction: float = MIN_FRACTION):
    """The front and the secondary peaks behind it in one velocity profile.

    A peak is a maximal run of beads moving forward (v > 0), at its fastest bead.

    Args:
        v: the beads' velocities [m/s] at one time.
        x0: the beads' rest positions [m].
        min_fraction: the smallest amplitude kept, relative to the front's.

    Returns:
        (the front, a :class:`Peak`; the peaks entirely behind it, nearest first).
    """
    v = np.asarray(v, dtype=np.float64)
    runs = forward_runs(v)
    peaks = []
    for first, last in runs:
        i = int(first + np.argmax(v[first:last + 1]))
        peaks.append(Peak(i, float(x0[i]), float(v[i]), int(first), int(last)))
    front = max(peaks, key=lambda p: p.amplitude)
    behind = [p for p in peaks if p.last < front.first
              and p.amplitude >= min_fraction * front.amplitude]
    return front, sorted(behind, key=lambda p: -p.index)


def matching_peaks(peaks_a, peaks_b, position_tol: int = POSITION_TOL,
                   amplitude_tol: float = AMPLITUDE_TOL):
    """The peaks of one run that a second run confirms: those :func:`check_peaks`
    agrees.

    Args:
        peaks_a: the first run's peaks (:class:`Peak`).
        peaks_b: the second run's.
        position_tol: the largest difference of their fastest beads [beads].
        amplitude_tol: the largest relative difference of their amplitudes.

    Returns:
        The peaks of ``peaks_a`` with a peak of ``peaks_b`` within both tolerances.
    """
    return [c.peak for c in check_peaks(peaks_a, peaks_b, position_tol, amplitude_tol)
            if c.agreed]


@dataclass(frozen=True)
class PeakCheck:
    """One peak of a run against the nearest peak of a second run."""

    peak: Peak
    match: Peak | None  # the second run's peak nearest in bead index (None: it has none)
    agreed: bool
    reason: str  # why it is not confirmed ("" when agreed)

    @property
    def shift(self) -> int | None:
        """Bead index of the match minus the peak's (None without a match)."""
        return None if self.match is None else self.match.index - self.peak.index

    @property
    def amplitude_change(self) -> float | None:
        """(match amplitude - peak amplitude) / match amplitude."""
        if self.match is None:
            return None
        return (self.match.amplitude - self.peak.amplitude) / abs(self.match.amplitude)


def check_peaks(peaks_a, peaks_b, position_tol: int = POSITION_TOL,
                amplitude_tol: float = AMPLITUDE_TOL, other: str = "dt/2") -> list[PeakCheck]:
    """Every peak of one run with the verdict of :func:`matching_peaks`, and why.

    Args:
        peaks_a: the first run's peaks (:class:`Peak`).
        peaks_b: the second run's.
        position_tol: the largest difference of their fastest beads [beads].
        amplitude_tol: the largest relative difference of their amplitudes.
        other: how the reasons name the second run.

    Returns:
        A :class:`PeakCheck` per peak of ``peaks_a``: confirmed or not, and when not,
        why (no peak within ``position_tol`` beads, or the nearest one's amplitude
        differs by more than ``amplitude_tol``).
    """
    checks = []
    for p in peaks_a:
        near = [q for q in peaks_b if abs(p.index - q.index) <= position_tol]
        agreeing = [q for q in near
                    if abs(p.amplitude - q.amplitude) <= amplitude_tol * abs(q.amplitude)]
        if agreeing:
            checks.append(PeakCheck(p, agreeing[0], True, ""))
            continue
        nearest = min(peaks_b, key=lambda q: abs(q.index - p.index), default=None)
        if near:
            q = min(near, key=lambda q: abs(q.amplitude - p.amplitude))
            change = (q.amplitude - p.amplitude) / abs(q.amplitude)
            reason = (f"amplitude differs by {change:+.1%} (> {amplitude_tol:.0%}) at "
                      f"{other}")
            checks.append(PeakCheck(p, q, False, reason))
        elif nearest is None:
            checks.append(PeakCheck(p, None, False, f"no peak at all at {other}"))
        else:
            reason = (f"no peak within {position_tol} bead at {other} (nearest "
                      f"{nearest.index - p.index:+d} beads)")
            checks.append(PeakCheck(p, nearest, False, reason))
    return checks


def gaps_between_peaks(v, u, peaks):
    """What lies between consecutive secondary peaks.

    Args:
        v: the beads' velocities [m/s].
        u: their displacements [m].
        peaks: the secondary peaks (:func:`find_peaks_behind_front`).

    Returns:
        (the fraction of the beads strictly between consecutive peaks that move
        backwards, v < 0; the fraction of their contacts that are open, delta < 0);
        NaN where there are none.
    """
    v = np.asarray(v)
    delta = np.asarray(u)[:-1] - np.asarray(u)[1:]
    backward, total, open_, contacts = 0, 0, 0, 0
    ordered = sorted(peaks, key=lambda p: p.index)
    for a, b in zip(ordered[:-1], ordered[1:], strict=True):
        beads = np.arange(a.last + 1, b.first)
        if beads.size == 0:
            continue
        backward += int(np.sum(v[beads] < 0))
        total += beads.size
        cs = np.arange(a.last + 1, b.first - 1)  # contacts with both beads in the gap
        open_ += int(np.sum(delta[cs] < 0))
        contacts += cs.size
    return (backward / total if total else float("nan"),
            open_ / contacts if contacts else float("nan"))


def peak_speeds(snapshots):
    """The speeds of the secondary peaks.

    Args:
        snapshots: (t [s], peaks) at successive times, the peaks nearest the front
            first (:func:`find_peaks_behind_front`).

    Returns:
        The speed [m/s] of the k-th peak (k = 0 nearest the front), for every k found
        at all the times, by a straight-line fit of its rest position against time.
    """
    count = min(len(p) for _, p in snapshots)
    t = np.array([s[0] for s in snapshots])
    speeds = []
    for k in range(count):
        x = np.array([s[1][k].position for s in snapshots])
        speeds.append(float(np.polyfit(t, x, 1)[0]))
    return speeds
