import numpy as np

from ..analysis import width_growth
from .common import new

NAME = "fig5"
CAPTION = ("Double-logarithmic plot of the width of the front wave versus time. The dashed "
           "line corresponds to the function f(x) ~ x^beta showing an increase of the width "
           "with a power law. Inset numbers: beta with the front edge at other thresholds, each "
           "the fitted beta plus the change that threshold causes in a fit on 30 snapshots.")


def make(results, summary, plan):
    main = results["main"]
    d = main.data
    t, w = d.t.values[1:], d.front_width.values[1:]
    fit = width_growth(main)
    fig, ax = new()
    ax.loglog(t, w, lw=0.6, color="0.4", label=f"L(t), threshold {main.run.front_threshold:g} A")
    tt = np.geomspace(fit.t_min, fit.t_max, 50)
    ax.loglog(tt, fit(tt), "k--", label=f"t^{fit.exponent:.4f} (fit, {fit.t_min:.2g}-"
              f"{fit.t_max:.2g} s)")
    text = "\n".join([f"threshold {th}: beta = {v['beta']:.4f}"
                      for th, v in summary["beta"]["by_threshold"].items()]
                     + ["(other thresholds: shifted by the change", "measured on 30 snapshots)"])
    ax.text(0.97, 0.05, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("front width L [beads]")
    ax.legend(loc="upper left")
    return fig
