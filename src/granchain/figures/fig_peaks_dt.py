from .common import new

NAME = "fig_peaks_dt"
CAPTION = ("Secondary peaks at the final time against the time step: every forward-moving "
           "run above 1% of the front amplitude (raw), those confirmed by the run at dt/2, "
           "and those confirmed consecutively from the front.")


def make(results, summary, plan):
    rows = summary["secondary_peaks"]["by_dt"]
    dts = [r["dt_s"] for r in rows]
    fig, ax = new()
    ax.semilogx(dts, [r["raw"] for r in rows], "o-", label="raw")
    ax.semilogx(dts, [r["agreed"] for r in rows], "s-", label="agreed with dt/2")
    ax.semilogx(dts, [r["agreed_from_front"] for r in rows], "^-",
                label="agreed, consecutive from the front")
    ax.axhline(summary["secondary_peaks"]["paper"], color="k", ls=":", lw=0.8,
               label="paper (visible)")
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("number of peaks")
    ax.set_yscale("symlog", linthresh=10)
    ax.legend()
    return fig
