from ..plots import contacts
from .common import new, time_axis_ms

NAME = "fig7"
CAPTION = ("Spatio-temporal evolution of beads contacts. The first one hundred contact points "
           "of the chain are on the horizontal axis and time is on the vertical axis. The "
           "distribution of contacts is computed every 10^-5 s, from 10^-5 s till "
           "2.5x10^-3 s. A white square means that there is no contact between two beads "
           "whereas a grey one means that the beads are in contact.")


def make(results, summary, plan):
    fig, ax = new(5.0, 5.6)
    contacts(results["main"], ax, until=plan.contacts_until)
    time_axis_ms(ax, "y")
    return fig
