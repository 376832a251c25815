import numpy as np
from matplotlib.ticker import MaxNLocator

from .common import new

NAME = "fig_peaks_dt"
CAPTION = ("Secondary peaks at the final time against the time step: every forward-moving "
           "run above 1% of the front amplitude (raw), those confirmed by the run at dt/2, "
           "and those counted (confirmed, as is every peak between them and the front). The "
           "dotted line is the paper's five peaks at dt = 1e-8 s and its 'decreasing of "
           "one order of magnitude the resolution allows us to observe another peak', read "
           "as one more peak per decade of dt.")


def make(results, summary, plan):
    peaks = summary["secondary_peaks"]
    rows = sorted(peaks["by_dt"], key=lambda r: r["dt_s"])
    dts = np.array([r["dt_s"] for r in rows])
    fig, (top, bottom) = new(7.5, 5.0, rows=2)
    top.semilogx(dts, [r["raw"] for r in rows], "o-", label="raw")
    top.semilogx(dts, [r["agreed"] for r in rows], "s-", label="confirmed at $\\Delta t/2$")
    top.set_ylabel("number of runs of $v_i > 0$")
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    bottom.semilogx(dts, [r["agreed_from_front"] for r in rows], "^-", color="tab:green",
                    label="counted (from the front)")
    grid = np.geomspace(dts.min(), dts.max(), 50)
    paper = peaks["paper"] + np.log10(plan.dt / grid)
    bottom.semilogx(grid, paper, "k:", lw=0.9,
                    label="paper: 5 at $10^{-8}$ s, one more per decade")
    bottom.set_ylabel("counted peaks")
    bottom.yaxis.set_major_locator(MaxNLocator(integer=True))
    bottom.set_xlabel("$\\Delta t$ [s]")
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in (top, bottom):
        ax.set_xlim(dts.min() / 1.3, dts.max() * 1.3)
    return fig
