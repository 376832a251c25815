import numpy as np

from ..analysis import amplitude_decay, local_maxima
from .common import MS, new, time_axis_ms

NAME = "fig4"
CAPTION = ("Double-logarithmic plot of the amplitude of the front wave versus time. After a "
           "fast increase it decreases and oscillates. The dashed line corresponds to the "
           "function f(x) ~ x^-alpha which fits the envelope of the maxima of the amplitude "
           "curve.")


def make(results, summary, plan):
    main = results["main"]
    d = main.data
    t, a = d.t.values[1:], d.front_amplitude.values[1:]
    fit = amplitude_decay(main)
    tp, ap = local_maxima(t, a)
    alpha = summary["alpha"]
    fig, ax = new()
    ax.loglog(t * MS, a, lw=0.5, color="0.55", label="$A(t)$")
    ax.loglog(tp * MS, ap, ".", ms=2, color="tab:blue", label="local maxima")
    tt = np.geomspace(fit.t_min, fit.t_max, 50)
    ax.loglog(tt * MS, fit(tt), "k--",
              label=(f"$\\propto t^{{-\\alpha}}$, $\\alpha$ = {alpha['ours']:.4f} "
                     f"$\\pm$ {alpha['stat']:.1g} (stat) $\\pm$ {alpha['sys']:.1g} (sys); "
                     f"fit {fit.t_min * MS:.2g}–{fit.t_max * MS:.3g} ms"))
    time_axis_ms(ax)
    ax.set_ylabel("front amplitude $A$ [m/s]")
    ax.legend(loc="lower right")
    return fig
