import numpy as np
from matplotlib.patches import Patch

from .common import MS, new, time_axis_ms

NAME = "fig_first_beads"
CAPTION = ("Evolution of the ten first beads of the chain from 0 s to 9x10^-5 s (the paper's "
           "commented-out Fig. 8). White beads have velocities less or equal to zero whereas "
           "black beads are moving with positive velocities.")


def make(results, summary, plan):
    d = results["main"].data
    t = d.t_snap.values
    sel = t <= plan.first_beads_until * (1 + 1e-9)
    moving = (d.v.values[sel, :10] > 0).astype(float)
    ts = t[sel] * MS
    half = 0.5 * (ts[1] - ts[0]) if ts.size > 1 else 0.0005
    fig, ax = new(3.6, 5.0)
    ax.imshow(moving, cmap="Greys", vmin=0, vmax=1, aspect="auto", origin="lower",
              interpolation="nearest", extent=(-0.5, 9.5, ts[0] - half, ts[-1] + half))
    ax.set_xticks(np.arange(10))
    ax.set_xlabel("bead $i$")
    time_axis_ms(ax, "y")
    ax.tick_params(top=False, right=False)
    fig.legend(handles=[Patch(facecolor="k", edgecolor="k", label="$v_i > 0$"),
                        Patch(facecolor="w", edgecolor="k", label="$v_i \\leq 0$")],
               loc="outside upper center", ncol=2)
    return fig
