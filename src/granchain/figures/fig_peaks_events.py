import numpy as np
from matplotlib.ticker import MaxNLocator

from ..reproduce.plan import events_run_name
from .common import MS, new

NAME = "fig_peaks_events"
NUMBERED = 12  # counted peaks numbered in the top panel (the rest marked)
CAPTION = ("Secondary peaks with every contact switch located (events integrator). Top: "
           "the velocities behind the front at the final time at the two finest dt (a "
           "decade apart) and with fixed-step gear5 at 1e-8 s; the counted peaks are "
           "numbered (beyond the twelfth, marked), and the next ones crossed (the text "
           "says why they are not counted). Middle: peaks counted from the front "
           "against dt, for the events integrator (against its finest dt) and for gear5 "
           "(against dt/2). Bottom: the finite-time Lyapunov exponent of each "
           "renormalisation interval behind the front, and its mean (the band: stat and "
           "sys added).")


def make(results, summary, plan):
    e = summary["events_peaks"]
    finest, decade = e["compared_dt_s"]
    fig, (top, middle, bottom) = new(7.0, 8.0, rows=3)
    fine = results[events_run_name(finest)].data
    coarse = results[events_run_name(decade)].data
    gear = results["main"].data
    v = fine.v.values[-1]
    front = int(np.argmax(v))
    beads = fine.bead.values
    resolved = e["resolved"]
    beyond = e.get("next", [])  # the next peaks, not counted (each with its reason)
    lo = max(0, min([front - 300] + [p["bead"] - 40 for p in resolved + beyond[:1]]))
    sl = slice(lo, min(beads.size, front + 15))
    top.plot(beads[sl], gear.v.values[-1][sl], color="tab:blue", lw=0.8,
             label=f"gear5, $\\Delta t$ = {plan.dt:g} s")
    top.plot(beads[sl], coarse.v.values[-1][sl], color="tab:orange", lw=1.4, ls="--",
             label=f"events, $\\Delta t$ = {decade:g} s")
    top.plot(beads[sl], v[sl], color="k", lw=0.8, label=f"events, $\\Delta t$ = {finest:g} s")
    numbered = resolved[:NUMBERED]
    for k, p in enumerate(numbered, start=1):
        top.annotate(str(k), (p["bead"], min(p["amplitude_m_per_s"], 2.2) + 0.1),
                     ha="center", fontsize=7, color="tab:red")
    rest = resolved[NUMBERED:]
    if rest:
        top.plot([p["bead"] for p in rest],
                 [min(p["amplitude_m_per_s"], 2.2) + 0.15 for p in rest], "v",
                 color="tab:red", ms=3, ls="none",
                 label=f"counted peaks {NUMBERED + 1} to {len(resolved)}")
    shown = [p for p in beyond if p["bead"] >= lo]
    if shown:
        top.plot([p["bead"] for p in shown],
                 [min(p["amplitude_m_per_s"], 2.2) + 0.15 for p in shown], "x",
                 color="0.3", ms=5, ls="none",
                 label="the next peaks, not counted (see the text)")
    top.axhline(0, color="0.6", lw=0.5)
    top.set_ylim(-0.6, 2.5)
    top.set_xlabel("bead $i$")
    top.set_ylabel("$v_i$ [m/s]")
    top.set_title(f"$t$ = {e['time_s'] * MS:.4g} ms: {e['counted']} peaks counted "
                  f"(the paper: {e['paper']})")
    top.legend(loc="upper left")
    rows = sorted(e["by_dt"], key=lambda r: r["dt_s"])
    middle.semilogx([r["dt_s"] for r in rows[1:]], [r["agreed_from_front"] for r in rows[1:]],
                    "o-", color="k", label=f"events, against $\\Delta t$ = {finest:g} s")
    middle.semilogx([finest], [rows[0]["agreed_from_front"]], "o", color="k", mfc="none",
                    label=f"events {finest:g} s, against {decade:g} s")
    fixed = sorted(summary["secondary_peaks"]["by_dt"], key=lambda r: r["dt_s"])
    middle.semilogx([r["dt_s"] for r in fixed], [r["agreed_from_front"] for r in fixed],
                    "s-", color="tab:blue", label="gear5, against $\\Delta t/2$")
    middle.axhline(e["paper"], color="0.5", ls=":", lw=0.9, label="the paper")
    middle.yaxis.set_major_locator(MaxNLocator(integer=True))
    middle.set_xlabel("$\\Delta t$ [s]")
    middle.set_ylabel("peaks counted")
    middle.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    lyap = e.get("lyapunov")
    if lyap:
        omega = lyap["omega"]
        stretches = np.array(lyap["stretches"]) / (lyap["interval"] * omega)
        times = lyap["t_start"] + lyap["interval"] * (np.arange(stretches.size) + 0.5)
        skip = lyap["transient"]
        bottom.plot(times[skip:] * MS, stretches[skip:], ".", color="k", ms=3,
                    label="each interval")
        bottom.plot(times[:skip] * MS, stretches[:skip], ".", color="0.6", ms=3,
                    label="transient (left out)")
        band = lyap["stat"] + lyap["sys"]
        bottom.axhspan(lyap["exponent"] - band, lyap["exponent"] + band, color="tab:red",
                       alpha=0.2, lw=0)
        bottom.axhline(lyap["exponent"], color="tab:red",
                       label=f"mean {lyap['exponent']:.3f} $\\omega$")
        bottom.set_xlabel("$t$ [ms]")
        bottom.set_ylabel("$\\lambda$ [$\\omega$]")
        bottom.legend(loc="upper right")
    else:
        bottom.set_axis_off()
    return fig
