from .common import MS, new

NAME = "fig2"
CAPTION = ("Velocities of the beads after 1.4x10^-2 s. Below, behind the front: the secondary "
           "peaks counted in the text (numbered: confirmed by the run at dt/2, as is every "
           "peak between them and the front) and the next ones, each marked with why it is "
           "not counted.")


def make(results, summary, plan):
    d = results["main"].data
    snap = d.isel(t_snap=-1)
    fig, (ax, zoom) = new(6.0, 5.6, rows=2)
    ax.plot(d.bead, snap.v, lw=0.7, color="k")
    ax.set_xlabel("bead $i$")
    ax.set_ylabel("velocity $v_i$ [m/s]")
    ax.set_title(f"$t$ = {float(snap.t_snap) * MS:.4g} ms")
    checked = summary["secondary_peaks"]["checked"]
    front = int(d.front_index[-1])
    lo = max(0, min([front - 260] + [c["bead"] - 15 for c in checked]))
    v = snap.v.values
    zoom.plot(d.bead[lo:], v[lo:], lw=0.8, color="k")
    zoom.axhline(0, color="0.6", lw=0.5)
    top = 2.2
    counted = [c for c in checked if c["counted"]]
    confirmed = [c for c in checked if c["agreed"] and not c["counted"]]
    unconfirmed = [c for c in checked if not c["agreed"]]
    mark = 0.06 * top

    def height(c):
        return min(c["amplitude_m_per_s"], top - 3 * mark) + mark

    for group, marker, color, face, label in (
            (counted, "v", "tab:red", "tab:red",
             f"counted ({len(counted)}): confirmed at $\\Delta t/2$"),
            (confirmed, "v", "tab:orange", "none", "confirmed, after an unconfirmed peak"),
            (unconfirmed, "x", "0.3", "0.3", "not confirmed at $\\Delta t/2$ (see the text)")):
        if group:
            zoom.plot([c["bead"] for c in group], [height(c) for c in group], marker,
                      ls="none", ms=6, color=color, mfc=face, label=label)
    for k, c in enumerate(counted, start=1):
        zoom.annotate(str(k), (c["bead"], height(c) + mark), ha="center", fontsize=7,
                      color="tab:red")
    zoom.set_ylim(-0.6, top)
    zoom.set_xlim(lo, d.bead.values[-1])
    zoom.set_xlabel("bead $i$")
    zoom.set_ylabel("$v_i$ [m/s]")
    zoom.set_title("behind the front; between the peaks beads move backwards")
    zoom.legend(loc="upper left")
    return fig
