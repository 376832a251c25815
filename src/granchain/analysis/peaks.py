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
    index: int  # bead of the largest velocity
    position: float  # its rest position x_i0 [m]
    amplitude: float  # [m/s]
    first: int  # first and last bead of the run
    last: int

    @property
    def width(self) -> int:
        return self.last - self.first + 1


def forward_runs(v):
    """(first, last) bead of every maximal run of beads with v > 0."""
    pos = np.concatenate(([0], (np.asarray(v) > 0).astype(np.int8), [0]))
    edges = np.flatnonzero(np.diff(pos))
    return list(zip(edges[::2], edges[1::2] - 1, strict=True))


def find_peaks_behind_front(v, x0, min_fraction: float = MIN_FRACTION):
    """The front (as a Peak) and the list of secondary peaks behind it, nearest first."""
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
    """The peaks of ``peaks_a`` that ``peaks_b`` confirms (same bead +- position_tol,
    amplitude within amplitude_tol)."""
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
                amplitude_tol: float = AMPLITUDE_TOL) -> list[PeakCheck]:
    """Every peak of ``peaks_a`` with the verdict of :func:`matching_peaks` and, when the
    second run does not confirm it, why: no peak within ``position_tol`` beads, or the
    nearest one's amplitude differs by more than ``amplitude_tol``."""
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
                      f"dt/2")
            checks.append(PeakCheck(p, q, False, reason))
        elif nearest is None:
            checks.append(PeakCheck(p, None, False, "no peak at all at dt/2"))
        else:
            reason = (f"no peak within {position_tol} bead at dt/2 (nearest "
                      f"{nearest.index - p.index:+d} beads)")
            checks.append(PeakCheck(p, nearest, False, reason))
    return checks


def gaps_between_peaks(v, u, peaks):
    """For the beads strictly between consecutive secondary peaks: the fraction moving
    backwards (v < 0) and the fraction of their contacts that are open (delta < 0)."""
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
    """Speeds [m/s] of the k-th secondary peak (k = 0 nearest the front) from a list of
    (t, peaks) at successive times, by a straight-line fit of its position."""
    count = min(len(p) for _, p in snapshots)
    t = np.array([s[0] for s in snapshots])
    speeds = []
    for k in range(count):
        x = np.array([s[1][k].position for s in snapshots])
        speeds.append(float(np.polyfit(t, x, 1)[0]))
    return speeds
