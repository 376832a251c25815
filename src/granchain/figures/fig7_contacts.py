from .common import MS, new, time_axis_ms

NAME = "fig7"
CAPTION = ("Spatio-temporal evolution of beads contacts. The first one hundred contact points "
           "of the chain are on the horizontal axis and time is on the vertical axis. The "
           "distribution of contacts is computed every 10^-5 s, from 10^-5 s till "
           "2.5x10^-3 s. A white square means that there is no contact between two beads "
           "whereas a grey one means that the beads are in contact.")


def make(results, summary, plan):
    d = results["main"].data
    sel = d.t_contact.values <= plan.contacts_until * (1 + 1e-9)
    grid = d.contact.values[sel]
    t = d.t_contact.values[sel] * MS
    half = 0.5 * (t[1] - t[0]) if t.size > 1 else 0.005
    fig, ax = new(5.0, 5.6)
    ax.imshow(grid, cmap="Greys", vmin=0, vmax=2.2, aspect="auto", origin="lower",
              interpolation="nearest",
              extent=(-0.5, grid.shape[1] - 0.5, t[0] - half, t[-1] + half))
    ax.set_xlabel("contact $j$ (between beads $j$ and $j+1$)")
    time_axis_ms(ax, "y")
    ax.tick_params(top=False, right=False)
    return fig
