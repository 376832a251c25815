from .common import MS, new, time_axis_ms

NAME = "fig_front_energy"
CAPTION = ("Energy decrease of the first wave versus time (the paper's commented-out figure): "
           "energy of the front's beads and contacts over the injected energy k delta0^2/2.")


def make(results, summary, plan):
    d = results["main"].data
    e0 = float(d.energy[0])
    fig, ax = new()
    ax.semilogx(d.t[1:] * MS, d.front_energy[1:] / e0, lw=0.6, color="k")
    time_axis_ms(ax)
    ax.set_ylabel("front energy $E_f\\,/\\,E_0$")
    return fig
