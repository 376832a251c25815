import numpy as np

from ..analysis import amplitude_decay, local_maxima
from .common import new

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
    fig, ax = new()
    ax.loglog(t, a, lw=0.5, color="0.5", label="A(t)")
    ax.loglog(tp, ap, ".", ms=2, color="tab:blue", label="local maxima")
    tt = np.geomspace(fit.t_min, fit.t_max, 50)
    ax.loglog(tt, fit(tt), "k--", label=f"t^-{-fit.exponent:.4f} (fit, {fit.t_min:.2g}-"
              f"{fit.t_max:.2g} s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("front amplitude A [m/s]")
    ax.legend()
    return fig
