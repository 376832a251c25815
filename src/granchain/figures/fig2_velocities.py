from .common import new

NAME = "fig2"
CAPTION = "Velocities of the beads after 1.4x10^-2 s."


def make(results, summary, plan):
    d = results["main"].data
    snap = d.isel(t_snap=-1)
    fig, (ax, zoom) = new(7.0, 6.0, rows=2)
    ax.plot(d.bead, snap.v, lw=0.7, color="k")
    ax.set_xlabel("bead i")
    ax.set_ylabel("velocity v_i [m/s]")
    ax.set_title(f"t = {float(snap.t_snap):.4g} s")
    resolved = summary["secondary_peaks"]["resolved"]
    front = int(d.front_index[-1])
    lo = max(0, front - 260)
    zoom.plot(d.bead[lo:], snap.v[lo:], lw=0.8, color="k")
    for p in resolved:
        zoom.axvline(p["bead"], color="tab:red", lw=0.6, ls=":")
    zoom.axhline(0, color="0.6", lw=0.5)
    zoom.set_ylim(-0.6, 2.2)
    zoom.set_xlabel("bead i")
    zoom.set_ylabel("v_i [m/s]")
    zoom.set_title(f"behind the front: {len(resolved)} peaks resolved (dotted); between "
                   "them beads move backwards", fontsize=9)
    return fig
