import numpy as np

from ..analysis import width_growth
from .common import MS, new, time_axis_ms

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
    beta = summary["beta"]
    fig, ax = new()
    ax.loglog(t * MS, w, lw=0.6, color="0.45",
              label=f"$L(t)$, edge at {main.run.front_threshold:g} $A$")
    tt = np.geomspace(fit.t_min, fit.t_max, 50)
    ax.loglog(tt * MS, fit(tt), "k--",
              label=(f"$\\propto t^{{\\beta}}$, $\\beta$ = {beta['ours']:.4f} $\\pm$ "
                     f"{beta['stat']:.1g} (stat) $\\pm$ {beta['sys']:.1g} (sys); "
                     f"fit {fit.t_min * MS:.2g}–{fit.t_max * MS:.3g} ms"))
    text = "\n".join([f"edge at {th} $A$: $\\beta$ = {v['beta']:.4f}"
                      for th, v in beta["by_threshold"].items()]
                     + ["(other edges: the fit shifted by the change",
                        "that edge causes on 30 snapshots)"])
    ax.text(0.97, 0.04, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=7)
    time_axis_ms(ax)
    ax.set_ylabel("front width $L$ [beads]")
    ax.legend(loc="upper left")
    return fig
