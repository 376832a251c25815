import numpy as np

from .common import new

NAME = "fig_first_beads"
CAPTION = ("Evolution of the ten first beads of the chain from 0 s to 9x10^-5 s (the paper's "
           "commented-out Fig. 8). White beads have velocities less or equal to zero whereas "
           "black beads are moving with positive velocities.")


def make(results, summary, plan):
    d = results["main"].data
    t = d.t_snap.values
    sel = t <= plan.first_beads_until * (1 + 1e-9)
    moving = (d.v.values[sel, :10] > 0).astype(float)
    fig, ax = new(4.5, 6.0)
    ax.imshow(moving, cmap="Greys", vmin=0, vmax=1, aspect="auto", origin="lower",
              interpolation="nearest", extent=(-0.5, 9.5, t[sel][0], t[sel][-1]))
    ax.set_xticks(np.arange(10))
    ax.set_xlabel("bead i")
    ax.set_ylabel("t [s]")
    return fig
