"""Shared figure helpers: one style for every figure, time axes in ms, saving.

Figures are ``matplotlib.figure.Figure`` objects drawn by the Agg canvas when saved: no
pyplot, so importing this module chooses no backend and leaves pyplot's state alone.
Symbols and exponents are matplotlib mathtext (``$u_i$``, ``$t^{-\\alpha}$``).
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path

import matplotlib as mpl
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

#: rc settings of every figure (applied while it is made and saved)
STYLE = {
    "font.size": 9.0,
    "axes.titlesize": 9.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "xtick.minor.visible": False,
    "legend.frameon": False,
    "lines.linewidth": 1.0,
    "axes.formatter.use_mathtext": True,
    "axes.formatter.limits": (-3, 4),
    "mathtext.fontset": "dejavusans",
    "savefig.dpi": 200,
}

MS = 1e3  # seconds to milliseconds


@contextmanager
def style():
    """The figures' rc settings, for making and saving figures."""
    with mpl.rc_context(STYLE):
        yield


def new(width=6.0, height=3.8, rows=1):
    """A figure of axes stacked vertically (constrained layout).

    Args:
        width: its width [inch].
        height: its height [inch].
        rows: how many axes.

    Returns:
        (figure, axes), axes one Axes or an array of ``rows``.
    """
    fig = Figure(figsize=(width, height), layout="constrained")
    ax = fig.subplots(rows, 1)
    return fig, ax


def time_axis_ms(ax, axis: str = "x", label: str = "$t$ [ms]"):
    """Label a time axis whose data were given in ms, with at most 6 round ticks.

    Args:
        ax: the Axes.
        axis: "x" or "y".
        label: the axis label.
    """
    target = ax.xaxis if axis == "x" else ax.yaxis
    target.set_label_text(label)
    if target.get_scale() == "linear":
        target.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))


def save(fig, directory: Path, name: str) -> list[Path]:
    """Write a figure as PNG and PDF, in the figures' style.

    Args:
        fig: the Figure.
        directory: where to write (created if missing).
        name: the file name, without suffix.

    Returns:
        The two paths.
    """
    directory.mkdir(parents=True, exist_ok=True)
    paths = [directory / f"{name}.png", directory / f"{name}.pdf"]
    with style():
        fig.savefig(paths[0])
        fig.savefig(paths[1])
    return paths
