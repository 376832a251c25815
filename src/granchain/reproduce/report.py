"""The self-contained HTML report: figures embedded, every number from summary.json."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from ..files import atomic_write


def _fmt(x, digits=5):
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}g}"
    return html.escape(str(x))


def _row(cells, tag="td"):
    return "<tr>" + "".join(f"<{tag}>{c}</{tag}>" for c in cells) + "</tr>"


def _compare(paper, ours):
    if isinstance(paper, (int, float)) and isinstance(ours, (int, float)) and paper:
        return f"{ours / paper:.5f}"
    return "-"


def _choices_text(by_choice: dict, spec: str) -> str:
    """Each analysis choice and its value (format ``spec``), escaped for HTML."""
    return html.escape("; ".join(f"{name}: {v:{spec}}" for name, v in by_choice.items()))


def main_table(s: dict) -> str:
    """The HTML table of the paper's numbers beside ours.

    Args:
        s: the summary (:func:`granchain.reproduce.summary.compute`).

    Returns:
        The table's HTML ("" where the summary holds none).
    """
    rows = [_row(["quantity", "paper", "ours", "ours / paper", "unit", "notes"], "th")]
    for k, e in s["sound_speed"].items():
        rows.append(_row([f"sound speed c_s, k = {k} N/m", _fmt(e["paper"], 6),
                          _fmt(e["ours"], 6), _compare(e["paper"], e["ours"]), e["unit"],
                          "c_s = 2R sqrt(k/m)"]))
    for k, e in s["front_speed"].items():
        fit = e["line_fit"]
        rows.append(_row([f"front speed, k = {k} N/m", _fmt(e["paper"], 5),
                          f"{_fmt(e['ours'], 6)} +- {e['resolution']:.2g} (one bead)",
                          _compare(e["paper"], e["ours"]), e["unit"],
                          f"{html.escape(e['method'])}; line fit over "
                          f"[{fit['window_s'][0]:.3g}, {fit['window_s'][1]:.3g}] s "
                          f"{fit['ours']:.2f} +- {fit['stat']:.2g} (stat) +- "
                          f"{fit['sys']:.2g} (sys) (least-squares stderr "
                          f"{fit['ols_stderr']:.1g} ignores the correlation); ours/c_s = "
                          f"{e['ratio_to_sound_speed']:.5f}"]))
    for key, label in (("alpha", "alpha (A ~ t^-alpha)"), ("beta", "beta (L ~ t^beta)")):
        e = s[key]
        rows.append(_row([label, _fmt(e["paper"]),
                          f"{e['ours']:.4f} +- {e['stat']:.1e} (stat) +- {e['sys']:.1e} (sys)",
                          _compare(e["paper"], e["ours"]), e["unit"],
                          f"fit over [{e['window_s'][0]:.3g}, {e['window_s'][1]:.3g}] s "
                          f"({e['n_points']} points, bootstrap blocks of "
                          f"{e['bootstrap_block_points']}; least-squares stderr "
                          f"{e['ols_stderr']:.1e} ignores their correlation); sys from: "
                          + _choices_text(e["sys_by_choice"], ".4f")]))
    e = s["v_f"]
    rows.append(_row(["v_f (collapse)", _fmt(e["paper"], 6),
                      f"{e['ours']:.2f} +- {e['stderr']:.2f} +- {e['sys']:.2f} (sys)",
                      _compare(e["paper"], e["ours"]),
                      e["unit"], f"alpha = {e['alpha']:g}, beta' = 1/3; joint fit v_f = "
                      f"{e['joint_fit']['v_f']:.2f}, alpha = {e['joint_fit']['alpha']:.4f}; "
                      f"centroid speed (line fit) {e['centroid_speed']:.2f} +- "
                      f"{e['centroid_line_fit']['stat']:.2f} (stat) +- "
                      f"{e['centroid_line_fit']['sys']:.2f} (sys) m/s; "
                      f"{html.escape(e['uncertainty_definition'])}: "
                      + _choices_text(e["sys_by_choice"], ".2f")]))
    for integ, e in s["energy_error"].items():
        rows.append(_row([f"max relative energy error, {integ}, dt = 1e-8 s",
                          html.escape(e["paper_statement"]), _fmt(e["ours"], 3), "-",
                          e["unit"], "over the main run"]))
    e = s["secondary_peaks"]
    o = e["ours"]
    rows.append(_row(["secondary peaks at the final time", f"{e['paper']} visible",
                      f"{o['agreed_from_front']} counted", "-", e["unit"],
                      f"raw {o['raw']}, agreed anywhere {o['agreed']}, agreed with Verlet "
                      f"{o['agreed_with_verlet_from_front']}; {html.escape(e['definition'])}"]))
    return "<table>" + "".join(rows) + "</table>"


def robustness_table(s: dict) -> str:
    """The HTML table of what moves alpha and beta: each analysis choice's shift.

    Args:
        s: the summary (:func:`granchain.reproduce.summary.compute`).

    Returns:
        The table's HTML ("" where the summary holds none).
    """
    r = s["robustness"]
    head = r["headline"]
    rows = [_row(["analysis choice", "alpha", "shift", "beta", "shift"], "th"),
            _row(["headline (stated definitions)", f"{head['alpha']:.5f}", "-",
                  f"{head['beta']:.5f}", "-"])]
    for c in r["choices"]:
        cells = [html.escape(c["choice"])]
        for key in ("alpha", "beta"):
            v = c[key]
            cells += (["-", "-"] if v is None
                      else [f"{v:.5f}", f"{v - head[key]:+.1e}"])
        rows.append(_row(cells))
    k_rows = [_row(["k [N/m]", "N", "dt [s]", "fit window [s]", "omega t over the window",
                    "alpha", "alpha - 1/6", "beta", "beta - 1/3"], "th")]
    for p in r["by_stiffness"]:
        k_rows.append(_row([
            f"{p['stiffness_N_per_m']:.0e}", p["n"], f"{p['dt_s']:g}",
            f"{p['fit_window_s'][0]:.3g} - {p['fit_window_s'][1]:.3g}",
            f"{p['omega_t_range'][0]:.0f} - {p['omega_t_range'][1]:.0f}",
            f"{p['alpha']:.5f} +- {p['alpha_stat']:.1e}", f"{p['alpha'] - 1 / 6:+.4f}",
            f"{p['beta']:.5f} +- {p['beta_stat']:.1e}", f"{p['beta'] - 1 / 3:+.4f}"]))
    return ("<p>What the analysis choices move (each shift enters the systematic "
            "uncertainty, the largest one):</p><table>" + "".join(rows) + "</table>"
            "<p>k at fixed times in seconds (+- the block-bootstrap statistical "
            "uncertainty):</p><table>" + "".join(k_rows) + "</table>"
            f"<p>Paper: alpha = {r['paper']['alpha']}, beta = {r['paper']['beta']} for all. "
            f"{html.escape(r['note'])}</p>")


def study_table(s: dict) -> str:
    """The HTML table of the integrator study: the largest energy error against dt and its order.

    Args:
        s: the summary (:func:`granchain.reproduce.summary.compute`).

    Returns:
        The table's HTML ("" where the summary holds none).
    """
    study = s["integrator_study"]["ours"]
    dts = list(next(iter(next(iter(study.values())).values()))["max_energy_error"])
    rows = [_row(["chain", "integrator", *[f"dt = {d} s" for d in dts], "order"], "th")]
    for r, integs in study.items():
        for integ, row in integs.items():
            rows.append(_row([r, integ, *[f"{row['max_energy_error'][d]:.3e}" for d in dts],
                              _fmt(row["order"], 3)]))
    return "<table>" + "".join(rows) + "</table>"


def peaks_table(s: dict) -> str:
    """The HTML table of the secondary peaks counted against dt (fixed step).

    Args:
        s: the summary (:func:`granchain.reproduce.summary.compute`).

    Returns:
        The table's HTML ("" where the summary holds none).
    """
    e = s["secondary_peaks"]
    rows = [_row(["dt [s]", "compared with", "raw", "agreed", "agreed from the front"], "th")]
    for r in e["by_dt"]:
        rows.append(_row([f"{r['dt_s']:g}", f"{r['compared_with_dt_s']:g}", r["raw"],
                          r["agreed"], r["agreed_from_front"]]))
    res = [_row(["bead", "x [m]", "amplitude [m/s]", "width [beads]", "speed [m/s]"], "th")]
    for p in e["resolved"]:
        res.append(_row([p["bead"], f"{p['position_m']:.3f}", f"{p['amplitude_m_per_s']:.4f}",
                         p["width_beads"], _fmt(p["speed_m_per_s"], 4)]))
    checked = [_row(["bead", "amplitude [m/s]", "at dt/2: bead, amplitude [m/s]",
                     "counted", "why not"], "th")]
    for c in e["checked"]:
        match = ("-" if c["match_bead"] is None
                 else f"{c['match_bead']}, {c['match_amplitude_m_per_s']:.4f}")
        checked.append(_row([c["bead"], f"{c['amplitude_m_per_s']:.4f}", match,
                             "yes" if c["counted"] else "no", html.escape(c["reason"])]))
    g = e["between_resolved_peaks"]
    return ("<table>" + "".join(rows) + "</table>"
            f"<p>{html.escape(e['paper_claim']['verdict'])}</p>"
            f"<p>The peaks nearest the front at the final time, as fig2 marks them "
            f"({html.escape(e['definition'])}):</p><table>" + "".join(checked) + "</table>"
            "<p>Counted peaks at the final time:</p>"
            "<table>" + "".join(res) + "</table>"
            f"<p>Between the resolved peaks {g['fraction_moving_backwards']:.0%} of the beads "
            f"move backwards and {g['fraction_of_contacts_open']:.0%} of their contacts are "
            "open.</p>")


def events_table(s: dict) -> str:
    """The HTML table of the secondary peaks of the events integrator against its dt.

    Args:
        s: the summary (:func:`granchain.reproduce.summary.compute`).

    Returns:
        The table's HTML ("" where the summary holds none).
    """
    e = s.get("events_peaks")
    if not e:
        return ""
    rows = [_row(["dt [s]", "compared with [s]", "max |dE|/E", "switches",
                  "switches shared", "shared until [ms]", "peaks counted", "run [s]"], "th")]
    for r in sorted(e["by_dt"], key=lambda r: -r["dt_s"]):
        until = r["switches_agree_until_s"]
        rows.append(_row([f"{r['dt_s']:g}", f"{r['compared_with_dt_s']:g}",
                          f"{r['energy_error']:.2e}", r["switches"], r["switches_shared"],
                          "all" if until == float("inf") else f"{until * 1e3:.3f}",
                          r["agreed_from_front"], f"{r['run_s']:.2f}"]))
    res = [_row(["peak", "bead", "x [m]", "amplitude [m/s]", "width [beads]", "speed [m/s]"],
                "th")]
    for k, p in enumerate(e["resolved"], start=1):
        res.append(_row([k, p["bead"], f"{p['position_m']:.3f}",
                         f"{p['amplitude_m_per_s']:.4f}", p["width_beads"],
                         _fmt(p["speed_m_per_s"], 4)]))
    orders = ", ".join(f"{o:.2f}" for o in e["energy_orders"])
    lyap = e.get("lyapunov")
    chaos = ""
    if lyap:
        chaos = (f"<p>Largest Lyapunov exponent behind the front over "
                 f"[{lyap['t_start']:g}, {lyap['t_end']:g}] s: {lyap['exponent']:.3f} "
                 f"+- {lyap['stat']:.3f} (stat: standard error of {lyap['blocks']} block means) +- "
                 f"{lyap['sys']:.3f} (sys: initial distance x100, interval x2) omega, "
                 f"omega = sqrt(k/m) = {lyap['omega']:.5g} rad/s; "
                 f"{lyap['first_half']:.3f} and {lyap['second_half']:.3f} over the two "
                 f"halves of the window. Two trajectories "
                 f"{lyap['separation']:g} delta0 apart, renormalised every "
                 f"{lyap['interval']:g} s (distance ||(du, dv/omega)|| over all beads). "
                 f"At this rate an error of 2^-52 delta0 reaches the smallest counted "
                 f"peak's amplitude in {lyap['rounding_to_peak_amplitude_s'] * 1e3:.2f} "
                 f"ms.</p>")
    return ("<p>" + html.escape(e["definition"]) + f". Energy error orders between "
            f"successive dt: {orders} (design order 8; errors below 1e-13 are rounding "
            "and left out).</p><table>" + "".join(rows) + "</table>"
            "<p>Peaks counted between the two finest dt, at the final time:</p><table>"
            + "".join(res) + "</table>" + chaos)


def write(out: Path, summary: dict, notes: list[str], figures: list[tuple[str, str, Path]],
          timing: dict) -> Path:
    """Write the reproduction's report.html: the tables, the notes, the figures and
    the timings.

    Args:
        out: the reproduction's folder.
        summary: the summary (as summary.json holds it).
        notes: the notes on where we differ from the paper.
        figures: (name, caption, PNG path) of each figure.
        timing: total, simulation and analysis times [s], workers, each run's compute time
            [s] and the reused runs.

    Returns:
        The report's path.
    """
    parts = ["<!doctype html><html><head><meta charset='utf-8'>",
             "<title>granchain: Shock propagation in a granular chain, reproduced</title>",
             "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;"
             "line-height:1.4}table{border-collapse:collapse;margin:1em 0;font-size:90%}"
             "td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}"
             "figure{margin:2em 0}img{max-width:100%}figcaption{font-size:90%}"
             ".note{background:#fff6dd;padding:.5em;border-left:3px solid #e0a000}</style>",
             "</head><body>",
             "<h1>Shock propagation in a granular chain, reproduced by granchain</h1>",
             f"<p>E. Hascoet, H. J. Herrmann and V. Loreto. Generated by granchain "
             f"{html.escape(summary['version'])} on {html.escape(summary['created'])}; "
             f"{'quick mode (reduced size)' if summary['plan']['quick'] else 'full size'}: "
             f"N = {summary['plan']['n']}, t_end = {summary['plan']['t_end_s']:g} s, "
             f"dt = {summary['plan']['dt_s']:g} s. Every number below was computed by this "
             "run; the paper's values are quoted.</p>",
             "<h2>The paper's numbers beside ours</h2>", main_table(summary),
             f"<p>Uncertainties of alpha, beta and the front speeds: "
             f"{html.escape(summary['alpha']['uncertainty_definition'])}.</p>"]
    if notes:
        parts.append("<h3>Where we differ</h3>")
        parts += [f"<p class='note'>{html.escape(n)}</p>" for n in notes]
    parts += ["<h2>Figures</h2>"]
    for name, caption, png in figures:
        data = base64.b64encode(png.read_bytes()).decode()
        parts.append(f"<figure id='{name}'><img alt='{name}' src='data:image/png;base64,{data}'>"
                     f"<figcaption><b>{name}</b> (figures/{name}.png, .pdf). "
                     f"{html.escape(caption)}</figcaption></figure>")
    parts += ["<h2>Robustness of the exponents (section 4.1)</h2>", robustness_table(summary),
              "<h2>Integrator study</h2>",
              f"<p>Maximum relative energy error over t = 0 to "
              f"{summary['integrator_study']['t_end_s']:g} s. "
              f"{html.escape(summary['integrator_study']['order_definition'])}.</p>",
              study_table(summary),
              "<h2>Secondary peaks against dt</h2>", peaks_table(summary),
              "<h2>Secondary peaks with every contact switch located</h2>",
              events_table(summary),
              "<h2>Width exponent against the front threshold</h2>",
              f"<p>{html.escape(summary['beta']['by_threshold_definition'])}.</p><table>",
              _row(["threshold (fraction of A)", "beta", "shift from the run's threshold",
                    "snapshot fit alone"], "th")]
    parts += [_row([th, f"{v['beta']:.4f}", f"{v['shift']:+.4f}",
                    f"{v['beta_snapshots']:.4f}"])
              for th, v in summary["beta"]["by_threshold"].items()]
    parts += ["</table>", "<h2>Time</h2>",
              f"<p>Total {timing['total_s']:.1f} s wall: simulations "
              f"{timing['simulations_s']:.1f} s on {timing['workers']} "
              f"process{'es' if timing['workers'] != 1 else ''}, analysis and "
              f"figures {timing['analysis_s']:.1f} s. Longest runs (each run's own compute "
              "time, from its result file): "
              + ", ".join(f"{k} {v:.1f} s" + (" (reused)" if k in timing["reused"] else "")
                          for k, v in sorted(timing["runs_s"].items(),
                                             key=lambda kv: -kv[1])[:5]) + ". "
              + (f"Reused from an earlier reproduction by the same kernels: "
                 f"{len(timing['reused'])} of {len(timing['runs_s'])} runs "
                 f"({', '.join(timing['reused'])}).</p>" if timing["reused"]
                 else "Every run was computed in this reproduction.</p>"),
              "</body></html>"]
    text = "\n".join(parts)
    return atomic_write(out / "report.html", lambda tmp: Path(tmp).write_text(text))
