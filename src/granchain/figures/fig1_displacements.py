from .common import MS, new

NAME = "fig1"
CAPTION = ("Displacements of the beads at propagation times equal to 6x10^-3 s, 10^-2 s "
           "and 1.4x10^-2 s.")


def make(results, summary, plan):
    d = results["main"].data
    fig, ax = new(7.0, 3.8)
    for t in plan.fig1_times:
        snap = d.sel(t_snap=t, method="nearest")
        ax.plot(d.bead, snap.u * 1e3, lw=0.8, label=f"$t$ = {float(snap.t_snap) * MS:.3g} ms")
    ax.set_xlabel("bead $i$")
    ax.set_ylabel("displacement $u_i$ [mm]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig
