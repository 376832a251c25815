"""From the plan's results to the numbers of the paper, ours beside theirs.

Every number here is computed from the runs; the paper's values are quoted from
Hascoet, Herrmann & Loreto with the precision they were printed with.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import linregress

from .. import analysis as an
from .plan import PAPER_K, Plan, _name_k, events_run_name, peaks_run_name

PAPER = {
    "sound_speed": {1e8: 3170.47, 1e7: 1002.59, 1e6: 317.05},
    "front_speed": {1e8: 3160.0, 1e7: 1000.0, 1e6: 316.0},
    "alpha": 0.17,
    "beta": 0.32,
    "v_f": 1001.5,
    "energy_error_gear5": 1e-6,
    "secondary_peaks": 5,
}
#: the paper's words on the peaks against the time step (section 3, on Fig. 2)
PAPER_PEAKS_QUOTE = ("decreasing of one order of magnitude the resolution allows us to "
                     "observe another peak")
#: peaks behind the counted ones that are shown and checked (fig2, the report)
PEAKS_SHOWN_BEYOND = 3
#: half a unit of the last digit the paper printed
PAPER_PRECISION = {"alpha": 0.005, "beta": 0.005, "v_f": 0.05, "front_speed": {
    1e8: 5.0, 1e7: 0.5, 1e6: 0.5}}


#: relative energy errors below this are rounding (sums of ~1e3 terms)
ROUNDOFF_FLOOR = 1e-12


def _fmt_order(order):
    return "-" if order is None else f"{order:.2f}"


def _k_key(k: float) -> str:
    return f"{k:.0e}"


def _run_for_k(plan: Plan, k: float, d0: float = 5e-4) -> str:
    return "main" if (k == PAPER_K and d0 == 5e-4) else f"{_name_k(k)}_d{d0 * 1e3:g}mm"


def _peaks(result, t=None):
    d = result.data
    snap = d.isel(t_snap=-1) if t is None else d.sel(t_snap=t, method="nearest")
    return an.find_peaks_behind_front(snap.v.values, d.x0.values)


def _consecutive(agreed, peaks):
    """How many peaks, counted from the front backwards, agree before the first that
    does not."""
    ids = {p.index for p in agreed}
    count = 0
    for p in peaks:
        if p.index not in ids:
            break
        count += 1
    return count


UNCERTAINTY_DEFINITION = (
    "stat: standard deviation of the slope under a moving-block bootstrap of the fitted "
    "points (blocks of twice the residuals' integrated autocorrelation time); sys: the "
    "largest change of the value under the choices in sys_by_choice (fit window start "
    "t_end/50 and t_end/5 against t_end/14, t_end halved (window [t_end/28, t_end/2]), "
    "and for the main run integrators verlet and rk4 and the other dt of the run set; "
    "for beta also the width threshold, applied as the shift it causes in the snapshot "
    "estimate). The same holds for the front speeds' line fits (the windows of each "
    "run); the speed between two front maxima is known to one bead over their time "
    "apart (the fastest bead is within half a bead of the profile's maximum)")


BY_THRESHOLD_DEFINITION = (
    "beta at each front threshold: the headline beta (every sample, the run's own "
    "threshold) plus the change that threshold causes in beta fitted on the 30 "
    "log-spaced snapshots, so that each threshold has one beta and the run's own "
    "threshold gives the headline value; beta_snapshots is that snapshot fit itself "
    "(30 points: it differs from the headline at the same threshold by its sampling)")


def _beta_by_threshold(central: float, by_threshold, threshold: float) -> dict:
    reference = by_threshold.get(float(threshold))
    out = {}
    for th, fit in by_threshold.items():
        shift = fit.exponent - reference.exponent if reference is not None else float("nan")
        out[f"{th:g}"] = {"beta": central + shift, "shift": shift,
                          "beta_snapshots": fit.exponent, "stderr_snapshots": fit.stderr}
    return out


def _choices(plan: Plan, results: dict, value, result=None) -> dict[str, float]:
    """``value(result, window)`` under each analysis choice (see UNCERTAINTY_DEFINITION):
    the fit window and t_end of ``result`` (None: the main run) and, for the main run,
    the other integrators and dt."""
    main = results["main"]
    result = main if result is None else result
    t_end = float(result.data.t[-1])
    choices = {"window start t_end/50": value(result, (t_end / 50, t_end)),
               "window start t_end/5": value(result, (t_end / 5, t_end)),
               "t_end/2 (window [t_end/28, t_end/2])": value(result,
                                                             (t_end / 28, t_end / 2))}
    if result is not main:
        return choices
    for name in ("main_verlet", "main_rk4"):
        choices[f"integrator {name[5:]}"] = value(results[name], None)
    for dt in sorted({d for pdt in plan.peak_dts for d in (pdt, pdt / 2)} - {plan.dt}):
        choices[f"dt = {dt:g} s"] = value(results[peaks_run_name(plan, dt)], None)
    return choices


def _analysis_choices(plan: Plan, results: dict, key: str, central: float, by_threshold,
                      threshold: float) -> dict[str, float]:
    """The value of alpha or beta under each analysis choice (see UNCERTAINTY_DEFINITION)."""
    def value(result, window):
        if key == "alpha":
            return -an.amplitude_decay(result, window).exponent
        return an.width_growth(result, window).exponent

    choices = _choices(plan, results, value)
    if key == "beta":
        reference = by_threshold.get(float(threshold))
        if reference is not None:
            for th, fit in by_threshold.items():
                if th != float(threshold):
                    choices[f"width threshold {th:g}"] = (central + fit.exponent
                                                          - reference.exponent)
    return choices


def compute(plan: Plan, results: dict, robustness=None,
            lyapunov=None) -> tuple[dict, list[str]]:
    """Every number of the reproduction, from its runs: what summary.json holds.

    Args:
        plan: the :class:`~granchain.reproduce.plan.Plan`.
        results: its runs, {name: :class:`~granchain.Result`}.
        robustness: the sweep store (xarray Dataset) of
            :func:`~granchain.reproduce.plan.robustness_sweep`, or None.
        lyapunov: the :class:`granchain.chaos.LyapunovEstimate` of the main chain, or
            None.

    Returns:
        (summary, notes), the numbers as a dict, each with its definition, uncertainty
        (``stat``, ``sys``) and the paper's value, and the notes on where we differ.
    """
    main = results["main"]
    chain = main.chain
    notes: list[str] = []
    window = an.fronts.default_window(main)
    s: dict = {"plan": {"quick": plan.quick, "n": plan.n, "t_end_s": plan.t_end,
                        "dt_s": plan.dt, "fit_window_s": list(window)}}

    # sound speed and front speed (section 3)
    s["sound_speed"], s["front_speed"] = {}, {}
    for k in plan.stiffnesses:
        res = results[_run_for_k(plan, k)]
        f = math.sqrt(PAPER_K / k)
        t1, t2 = 6e-3 * f * plan.scale, 1.4e-2 * f * plan.scale
        measured = an.front_speed_between_maxima(res, t1, t2)
        choices = _choices(plan, results, lambda r, w: an.front_speed_fit(r, w)[0], res)
        fitted = an.front_speed_with_uncertainty(res, choices)
        s["sound_speed"][_k_key(k)] = {"paper": PAPER["sound_speed"][k],
                                       "ours": res.chain.sound_speed, "unit": "m/s"}
        s["front_speed"][_k_key(k)] = {
            "paper": PAPER["front_speed"][k], "ours": measured, "unit": "m/s",
            "method": f"beads between the front maxima at t = {t1:.4g} and {t2:.4g} s",
            # the fastest bead is within half a bead of the profile's maximum at each
            # time, so their distance is known to one bead
            "resolution": 2.0 * res.chain.radius / (t2 - t1),
            "line_fit": {**fitted.as_dict(), "ols_stderr": an.front_speed_fit(res)[1],
                         "window_s": list(an.fronts.default_window(res))},
            "ratio_to_sound_speed": measured / res.chain.sound_speed}

    # amplitude and width exponents (section 4.1)
    amp = an.amplitude_decay(main)
    wid = an.width_growth(main)
    by_threshold = an.width_exponent_by_threshold(main, plan.width_thresholds)
    exponents = {}
    for key in ("alpha", "beta"):
        central = -amp.exponent if key == "alpha" else wid.exponent
        choices = _analysis_choices(plan, results, key, central, by_threshold,
                                    main.run.front_threshold)
        exponents[key] = an.exponent_with_uncertainty(main, key, choices)
    s["alpha"] = {"paper": PAPER["alpha"], **exponents["alpha"].as_dict(),
                  "stderr": exponents["alpha"].stat, "ols_stderr": amp.stderr,
                  "unit": "1", "window_s": [amp.t_min, amp.t_max], "fit": amp.as_dict(),
                  "uncertainty_definition": UNCERTAINTY_DEFINITION}
    s["beta"] = {"paper": PAPER["beta"], **exponents["beta"].as_dict(),
                 "stderr": exponents["beta"].stat, "ols_stderr": wid.stderr,
                 "unit": "1", "window_s": [wid.t_min, wid.t_max], "fit": wid.as_dict(),
                 "front_threshold": main.run.front_threshold,
                 "uncertainty_definition": UNCERTAINTY_DEFINITION,
                 "by_threshold": _beta_by_threshold(wid.exponent, by_threshold,
                                                    main.run.front_threshold),
                 "by_threshold_definition": BY_THRESHOLD_DEFINITION}
    sens = {}
    t_end = float(main.data.t[-1])
    for lo in (t_end / 50, t_end / 14, t_end / 5):
        sens[f"{lo:.3g}"] = {"alpha": -an.amplitude_decay(main, (lo, t_end)).exponent,
                             "beta": an.width_growth(main, (lo, t_end)).exponent}
    s["exponent_window_sensitivity"] = sens
    for key, fit in (("alpha", s["alpha"]), ("beta", s["beta"])):
        diff = abs(fit["ours"] - fit["paper"])
        if diff > PAPER_PRECISION[key] + 2 * fit["stat"] + fit["sys"]:
            other = [v[key] for v in sens.values()]
            notes.append(
                f"{key}: ours {fit['ours']:.4f} +- {fit['stat']:.1e} (stat) +- "
                f"{fit['sys']:.1e} (sys) (fit over "
                f"[{fit['window_s'][0]:.3g}, {fit['window_s'][1]:.3g}] s) differs from the "
                f"paper's {fit['paper']} by {diff:.3f}, more than its printed precision. "
                f"Moving the start of the fit window gives {min(other):.4f} to "
                f"{max(other):.4f}; Hinch's energy argument gives "
                f"{'1/6' if key == 'alpha' else '1/3'} = "
                f"{1 / 6 if key == 'alpha' else 1 / 3:.4f}. The paper does not state its fit "
                "window or its width threshold; we keep our stated definitions.")

    # scaling collapse (Fig. 6)
    times = plan.collapse_times
    col = an.best_collapse(main, times, alpha=PAPER["alpha"])
    joint = an.best_collapse(main, times, alpha=None)
    # the collapse's choices: alpha and beta' (the paper's against ours), its snapshots
    # (the other runs keep the final one only)
    in_ms = "{:.3g}-{:.3g} ms".format
    vf_choices = {
        f"alpha = ours ({s['alpha']['ours']:.4f})":
            an.best_collapse(main, times, alpha=s["alpha"]["ours"]).v_f,
        "alpha fitted with v_f": joint.v_f,
        f"beta' = ours ({s['beta']['ours']:.4f})":
            an.best_collapse(main, times, alpha=PAPER["alpha"], beta=s["beta"]["ours"]).v_f,
        f"snapshots {in_ms(times[0] * 1e3, times[-2] * 1e3)}":
            an.best_collapse(main, times[:-1], alpha=PAPER["alpha"]).v_f,
        f"snapshots {in_ms(times[1] * 1e3, times[-1] * 1e3)}":
            an.best_collapse(main, times[1:], alpha=PAPER["alpha"]).v_f}
    centroid = an.front_speed_with_uncertainty(
        main, _choices(plan, results,
                       lambda r, w: an.front_speed_fit(r, w, series="front_centroid")[0]),
        series="front_centroid")
    s["v_f"] = {"paper": PAPER["v_f"], "ours": col.v_f, "stderr": col.v_f_uncertainty,
                "sys": an.systematic(col.v_f, vf_choices), "sys_by_choice": vf_choices,
                "unit": "m/s", "alpha": col.alpha, "beta_prime": col.beta,
                "collapse_quality": col.quality,
                "uncertainty_definition": "stderr: half-width of the v_f interval where the "
                "collapse quality Q stays below 2 Q_min; sys: the largest change of v_f "
                "under the choices in sys_by_choice",
                "joint_fit": {"v_f": joint.v_f, "alpha": joint.alpha, "quality": joint.quality},
                "centroid_speed": centroid.value,
                "centroid_line_fit": centroid.as_dict(),
                "centroid_drift": an.centroid_drift(main),
                "sound_speed": chain.sound_speed}
    drift = s["v_f"]["centroid_drift"]
    notes.append(
        f"v_f against the centroid: the paper defines v_f as the speed of the front's centre "
        f"of mass; a straight line through our centroid gives {drift['line_speed']:.2f} "
        f"+- {centroid.stat:.2f} (stat) +- {centroid.sys:.2f} (sys) m/s "
        f"over [{drift['window_s'][0]:.3g}, {drift['window_s'][1]:.3g}] s, below the "
        f"collapse's v_f = {col.v_f:.2f} m/s. The front is asymmetric and spreads as "
        f"t^(1/3), so its centroid lags by b t^(1/3): fitting x_c = x0 + v t + b t^(1/3) "
        f"gives v = {drift['v_inf']:.2f} m/s (c_s = {chain.sound_speed:.2f} m/s) and b = "
        f"{drift['b']:.3g} m s^-1/3: the centroid's speed rises from "
        f"{drift['speed_at_start']:.2f} to {drift['speed_at_end']:.2f} m/s across the window, "
        "approaching v as t^(-2/3). The line fit and the collapse's v_f are both averages "
        "over a finite window of a speed that is still approaching its limit; they differ "
        "because they follow different points of a profile that changes shape.")
    if abs(col.v_f - PAPER["v_f"]) > (PAPER_PRECISION["v_f"] + 2 * col.v_f_uncertainty
                                      + s["v_f"]["sys"]):
        notes.append(f"v_f: ours {col.v_f:.2f} +- {col.v_f_uncertainty:.2f} +- "
                     f"{s['v_f']['sys']:.2f} (sys) m/s differs from the paper's "
                     f"{PAPER['v_f']} m/s beyond both uncertainties.")

    # energy conservation at dt = 1e-8 over the main run
    s["energy_error"] = {}
    for integ, name in (("gear5", "main"), ("verlet", "main_verlet"), ("rk4", "main_rk4")):
        err = float(results[name].data.energy_error.max())
        s["energy_error"][integ] = {
            "paper": PAPER["energy_error_gear5"] if integ == "gear5" else None,
            "paper_statement": {"gear5": "relative error lower than 1e-6",
                                "rk4": "less precise than Gear5",
                                "verlet": "not able to give a good enough precision"}[integ],
            "ours": err, "unit": "1"}

    # secondary peaks (section 4.2)
    s["secondary_peaks"], peak_note = secondary_peaks(results, plan)
    if peak_note:
        notes.append(peak_note)
    if plan.event_dts:
        s["events_peaks"], events_note = events_peaks(
            results, plan, lyapunov, s["secondary_peaks"]["ours"]["agreed_from_front"])
        notes.append(events_note)

    # integrator study: max energy error against dt, and the measured order
    study = {}
    for r in (0.0, 1.0):
        rows = {}
        for integ in ("verlet", "rk4", "gear5"):
            errs = {f"{d:g}": float(results[f"study_{integ}_r{r:g}_dt{d:g}"]
                                    .data.energy_error.max()) for d in plan.study_dts}
            dts = np.array(plan.study_dts)
            vals = np.array(list(errs.values()))
            ok = vals > ROUNDOFF_FLOOR
            order = (float(linregress(np.log(dts[ok]), np.log(vals[ok])).slope)
                     if ok.sum() >= 2 else None)
            rows[integ] = {"max_energy_error": errs, "order": order}
        study[f"r={r:g}"] = rows
    r0 = study["r=0"]
    r1 = study["r=1"]
    e8 = {k: v["ours"] for k, v in s["energy_error"].items()}
    notes.append(
        "integrators: at dt = 1e-8 s over the main run the largest relative energy errors "
        f"are verlet {e8['verlet']:.2e}, rk4 {e8['rk4']:.2e}, gear5 {e8['gear5']:.2e}: all "
        "below the paper's 1e-6, Verlet included, and RK4 no worse than Gear5. On the "
        "no-tension chain every method converges at order ~2 (verlet "
        f"{r0['verlet']['order']:.2f}, rk4 {r0['rk4']['order']:.2f}, gear5 "
        f"{r0['gear5']['order']:.2f}): the force has a kink at every contact opening and "
        "closing, where the solution is not smooth enough for a higher-order method to keep "
        "its order. On the harmonic chain (no kink) rk4 and gear5 recover high order ("
        f"{_fmt_order(r1['rk4']['order'])}, {_fmt_order(r1['gear5']['order'])}) until "
        f"rounding (~{ROUNDOFF_FLOOR:g}), while symplectic Verlet stays at "
        f"{r1['verlet']['order']:.2f} with a bounded, non-growing error.")
    s["integrator_study"] = {
        "paper": "Verlet not precise enough; Gear5 more precise than RK4; Gear5 < 1e-6 at "
                 "dt = 1e-8 s",
        "ours": study, "unit": "1", "t_end_s": plan.study_t_end,
        "order_definition": "slope of log(max relative energy error) against log(dt), over "
                            f"the points above the rounding floor {ROUNDOFF_FLOOR:g}"}

    # robustness of the exponents (section 4.1)
    s["robustness"] = robustness_summary(s, robustness, chain)

    # the front's energy (the paper's commented-out figure)
    e = main.data.front_energy.values
    e0 = float(main.data.energy[0])
    s["front_energy"] = {"ours": {"fraction_at_fit_start": float(
        e[np.searchsorted(main.data.t.values, window[0])] / e0),
        "fraction_at_end": float(e[-1] / e0)}, "unit": "1",
        "definition": "kinetic energy of the front's beads and elastic energy of its "
                      "contacts, over the injected energy k delta0^2 / 2"}
    return s, notes


def secondary_peaks(results: dict, plan: Plan) -> tuple[dict, str | None]:
    """The secondary peaks at the final time, counted against dt (the paper's section 3
    and 4.2), and a note where the count differs from the paper's five.

    A peak is counted when it and every peak between it and the front are confirmed by
    the run at dt/2 (:func:`granchain.analysis.peaks.check_peaks`). The peaks shown in
    fig2 are the counted ones and the next PEAKS_SHOWN_BEYOND, each with its verdict.

    Args:
        results: the reproduction's runs, {name: Result}.
        plan: the :class:`~granchain.reproduce.plan.Plan`.

    Returns:
        (the counts and peaks as a dict, the note or None).
    """
    main = results["main"]
    _, peaks = _peaks(main)
    by_dt = []
    checks_at = {}
    for pdt in plan.peak_dts:
        _, pa = _peaks(results[peaks_run_name(plan, pdt)])
        _, pb = _peaks(results[peaks_run_name(plan, pdt / 2)])
        checks = an.check_peaks(pa, pb)
        checks_at[pdt] = checks
        agreed = [c.peak for c in checks if c.agreed]
        by_dt.append({"dt_s": pdt, "compared_with_dt_s": pdt / 2, "raw": len(pa),
                      "agreed": len(agreed), "agreed_from_front": _consecutive(agreed, pa)})
    _, p_verlet = _peaks(results["main_verlet"])
    by_integrator = an.matching_peaks(peaks, p_verlet)
    main_row = next(r for r in by_dt if r["dt_s"] == plan.dt)
    n_resolved = main_row["agreed_from_front"]
    tracks = [(t, _peaks(main, t)[1]) for t in plan.peak_times]
    speeds = an.peaks.peak_speeds([(t, p[:n_resolved]) for t, p in tracks]) if n_resolved else []
    backward, open_ = an.gaps_between_peaks(main.data.v.values[-1], main.data.u.values[-1],
                                            peaks[:max(n_resolved, 2)])
    checked = []
    for i, c in enumerate(checks_at[plan.dt][:n_resolved + PEAKS_SHOWN_BEYOND]):
        counted = i < n_resolved
        reason = c.reason if not c.agreed else (
            "" if counted else "confirmed at dt/2, but a peak nearer the front is not: "
            "the count stops at the first unconfirmed peak")
        checked.append({"bead": c.peak.index, "amplitude_m_per_s": c.peak.amplitude,
                        "width_beads": c.peak.width, "agreed": c.agreed, "counted": counted,
                        "match_bead": None if c.match is None else c.match.index,
                        "match_amplitude_m_per_s": None if c.match is None
                        else c.match.amplitude, "reason": reason})
    claim = _paper_claim(by_dt, plan.dt)
    out = {
        "paper": PAPER["secondary_peaks"],
        "ours": {"raw": len(peaks), "agreed": main_row["agreed"],
                 "agreed_from_front": n_resolved,
                 "agreed_with_verlet_from_front": _consecutive(by_integrator, peaks)},
        "unit": "peaks", "time_s": plan.t_end,
        "definition": f"forward-moving runs of beads behind the front with amplitude >= "
                      f"{an.peaks.MIN_FRACTION:g} x the front's; agreed: same bead within "
                      f"{an.peaks.POSITION_TOL} and amplitude within "
                      f"{an.peaks.AMPLITUDE_TOL:.0%} in the run at dt/2; counted: agreed, "
                      "and so is every peak between it and the front",
        "resolved": [{"bead": p.index, "position_m": p.position, "amplitude_m_per_s":
                      p.amplitude, "width_beads": p.width,
                      "speed_m_per_s": speeds[i] if i < len(speeds) else None}
                     for i, p in enumerate(peaks[:n_resolved])],
        "checked": checked,
        "by_dt": by_dt,
        "paper_claim": claim,
        "between_resolved_peaks": {"fraction_moving_backwards": backward,
                                   "fraction_of_contacts_open": open_},
    }
    counts = ", ".join(f"{r['agreed_from_front']} at dt = {r['dt_s']:g} s" for r in by_dt)
    with_verlet = out["ours"]["agreed_with_verlet_from_front"]
    why = _why_not_counted(next((c for c in checked if not c["counted"]), None))
    note = (f"secondary peaks: {n_resolved} peaks behind the front are counted at dt = "
            f"{plan.dt:g} s (confirmed by dt/2), {with_verlet} agree between gear5 and "
            f"verlet (the paper saw five at dt = 1e-8 s).{why} Against dt: {counts}. "
            f"{claim['verdict']} {len(peaks)} forward-moving runs above "
            f"{an.peaks.MIN_FRACTION:g} A are found in all, most of them in the disordered "
            "region nearer the wall, where runs at different dt disagree. A one-ulp change "
            "of delta0 grows by 1e5 to 1e6 within 1.5 ms in this chain "
            "(tests/test_physics.py), so that region is sensitive to every rounding: the "
            "'numerical noise' of the paper.")
    return out, note


def _why_not_counted(peak: dict | None) -> str:
    """The report's sentence on the first visible peak beyond the counted ones."""
    if peak is None:
        return ""
    return f" The next visible peak (bead {peak['bead']}) is not counted: {peak['reason']}."


EVENTS_DEFINITION = (
    "the events integrator (every contact switch located; order 8) at each dt against "
    "its finest dt; counted: the peak and every peak between it and the front have a "
    "peak at the same bead within {tol} and amplitude within {amp:.0%} in the other run; "
    "the headline count is between two dt a decade apart")


def _leading_agreement(a, b) -> tuple[int, float]:
    """How many leading switches two runs' logs share (the same contact, the same way),
    and the time [s] of the first they do not (inf: none differs)."""
    n = min(a.event_time.size, b.event_time.size)
    same = ((a.event_contact.values[:n] == b.event_contact.values[:n])
            & (a.event_to.values[:n] == b.event_to.values[:n]))
    k = int(np.argmin(same)) if n and not same.all() else n
    t = float(a.event_time.values[k]) if k < a.event_time.size else math.inf
    return k, t


def events_peaks(results: dict, plan: Plan, lyapunov=None,
                 fixed_step_count: int | None = None) -> tuple[dict, str]:
    """The secondary peaks with every contact switch located (the events integrator),
    counted between its dt, against the fixed-step gear5 run (which counts
    ``fixed_step_count`` between dt and dt/2), with the chaos that bounds them (the
    Lyapunov exponent, when given).

    Args:
        results: the reproduction's runs, {name: Result}.
        plan: the :class:`~granchain.reproduce.plan.Plan`.
        lyapunov: the :class:`granchain.chaos.LyapunovEstimate`, or None.
        fixed_step_count: the peaks the fixed-step runs agree on.

    Returns:
        (the counts and peaks as a dict, the note).
    """
    dts = sorted(plan.event_dts)
    finest = dts[0]
    decade = next((d for d in dts if abs(d / finest - 10) < 1e-9), dts[1])
    runs = {d: results[events_run_name(d)] for d in dts}
    peaks_at = {d: _peaks(r)[1] for d, r in runs.items()}
    rows = []
    checks_at = {}
    for d in dts:
        other = decade if d == finest else finest
        checks = checks_at[d] = an.check_peaks(peaks_at[d], peaks_at[other],
                                               other=f"dt = {other:g} s")
        agreed = [c.peak for c in checks if c.agreed]
        shared, t_split = _leading_agreement(runs[d].data, runs[other].data)
        rows.append({"dt_s": d, "compared_with_dt_s": other, "raw": len(peaks_at[d]),
                     "agreed_from_front": _consecutive(agreed, peaks_at[d]),
                     "energy_error": float(runs[d].data.energy_error.max()),
                     "switches": int(runs[d].diagnostics["contact_switches"]),
                     "switches_shared": shared, "switches_agree_until_s": t_split,
                     "run_s": float(runs[d].diagnostics["run_s"])})
    counted = next(r for r in rows if r["dt_s"] == finest)["agreed_from_front"]
    peaks = peaks_at[finest]
    _, gear = _peaks(results["main"])
    with_gear5 = _consecutive(an.matching_peaks(peaks, gear), peaks)
    tracks = [(t, _peaks(runs[finest], t)[1]) for t in plan.peak_times]
    speeds = an.peaks.peak_speeds([(t, p[:counted]) for t, p in tracks]) if counted else []
    errors = [r["energy_error"] for r in rows]
    orders = [float(math.log(errors[i + 1] / errors[i]) / math.log(dts[i + 1] / dts[i]))
              for i in range(len(dts) - 1) if min(errors[i], errors[i + 1]) > 1e-13]
    out = {
        "definition": EVENTS_DEFINITION.format(tol=an.peaks.POSITION_TOL,
                                               amp=an.peaks.AMPLITUDE_TOL),
        "counted": counted, "compared_dt_s": [finest, decade],
        "agreed_with_gear5_from_front": with_gear5, "gear5_dt_s": plan.dt,
        "fixed_step_counted": fixed_step_count,
        "paper": PAPER["secondary_peaks"], "time_s": plan.t_end, "by_dt": rows,
        "energy_orders": orders,
        "resolved": [{"bead": p.index, "position_m": p.position, "amplitude_m_per_s":
                      p.amplitude, "width_beads": p.width,
                      "speed_m_per_s": speeds[i] if i < len(speeds) else None}
                     for i, p in enumerate(peaks[:counted])],
        "next": [{"bead": c.peak.index, "amplitude_m_per_s": c.peak.amplitude,
                  "agreed": c.agreed,
                  "reason": c.reason if not c.agreed
                  else (f"agrees at dt = {decade:g} s, but a peak nearer the front does "
                        "not: the count stops at the first that does not")}
                 for c in checks_at[finest][counted:counted + PEAKS_SHOWN_BEYOND]],
    }
    omega = math.sqrt(results["main"].chain.stiffness / results["main"].chain.mass)
    lyap_text = ""
    if lyapunov is not None:
        smallest = min((p.amplitude for p in peaks[:counted]), default=1.0)
        amplitude = smallest / (omega * results["main"].chain.delta0)  # in delta0
        t_reach = lyapunov.predictability_time(amplitude=amplitude)
        out["lyapunov"] = {**lyapunov.as_dict(), "unit": "omega = sqrt(k/m)",
                           "rounding_to_peak_amplitude_s": t_reach,
                           "peak_amplitude_delta0": amplitude}
        lyap_text = (
            f" The region behind them is chaotic: its largest Lyapunov exponent over "
            f"[{lyapunov.t_start:g}, {lyapunov.t_end:g}] s is {lyapunov.exponent:.3f} "
            f"+- {lyapunov.stat:.3f} (stat) +- {lyapunov.sys:.3f} (sys) omega "
            f"({lyapunov.first_half:.3f} and {lyapunov.second_half:.3f} in its two halves), "
            f"so at this rate an error at float64's rounding (2^-52 delta0) grows to the "
            f"smallest counted peak's amplitude ({amplitude:.2g} delta0 in displacement, "
            f"v/omega) in {t_reach * 1e3:.2f} ms ({t_reach * omega:.0f}/omega), against a "
            f"run of {plan.t_end * 1e3:g} ms.")
        if counted < len(peaks):
            lyap_text += (
                " What the paper called numerical noise is this chaos amplifying every "
                "error, its integrator's truncation at the kinks first and rounding after "
                "it: the peaks behind the counted ones differ between two runs whose energy "
                "errors are at rounding, and no float64 computation resolves them.")
        else:
            lyap_text += " Every peak this run shows agrees: the chaos has not reached them."
    fine_row = next(r for r in rows if r["dt_s"] == finest)
    decade_row = next(r for r in rows if r["dt_s"] == decade)
    if fine_row["switches_agree_until_s"] == math.inf:
        logs = (f"The two runs' switch logs are the same switch for switch "
                f"({fine_row['switches']} switches).")
    else:
        logs = (f"The two runs' switch logs are the same switch for switch for the first "
                f"{fine_row['switches_shared']} switches, to t = "
                f"{fine_row['switches_agree_until_s'] * 1e3:.2f} ms; the totals then differ "
                f"({fine_row['switches']} and {decade_row['switches']}).")
    why = _why_not_counted(out["next"][0] if out["next"] else None)
    note = (f"secondary peaks with every contact switch located: {counted} peaks agree "
            f"from the front between dt = {finest:g} s and {decade:g} s (energy errors "
            f"{fine_row['energy_error']:.1e} and {decade_row['energy_error']:.1e}; "
            f"fixed-step gear5 at {plan.dt:g} s counts {fixed_step_count} against dt/2), "
            f"and {with_gear5} of them agree with gear5 at dt = {plan.dt:g} s.{why} "
            f"{logs}{lyap_text}")
    return out, note


def _paper_claim(by_dt: list[dict], paper_dt: float) -> dict:
    """The paper's claim (PAPER_PEAKS_QUOTE) against the counts: one more peak for each
    decade of dt, tested from the paper's dt to the first dt at least ten times finer."""
    rows = sorted(by_dt, key=lambda r: -r["dt_s"])
    coarse = next(r for r in rows if r["dt_s"] == paper_dt)
    fine = next((r for r in rows if r["dt_s"] <= coarse["dt_s"] / 10 * (1 + 1e-9)), None)
    claim = {"paper_quote": PAPER_PEAKS_QUOTE, "tested": fine is not None}
    if fine is None:
        claim["verdict"] = (f"The paper's claim ('{PAPER_PEAKS_QUOTE}') needs dt down to "
                            f"{paper_dt / 10:g} s; this plan's finest is "
                            f"{rows[-1]['dt_s']:g} s (the full reproduce goes to 1e-09 s).")
        return claim
    decades = math.log10(coarse["dt_s"] / fine["dt_s"])
    gained = fine["agreed_from_front"] - coarse["agreed_from_front"]
    holds = gained >= math.floor(decades + 1e-9)
    claim.update(dt_coarse_s=coarse["dt_s"], count_coarse=coarse["agreed_from_front"],
                 dt_fine_s=fine["dt_s"], count_fine=fine["agreed_from_front"],
                 decades=decades, peaks_gained=gained, holds=holds)
    claim["verdict"] = (
        f"The paper: '{PAPER_PEAKS_QUOTE}'. From dt = {coarse['dt_s']:g} s to "
        f"{fine['dt_s']:g} s ({decades:.2f} decades) the count goes from "
        f"{coarse['agreed_from_front']} to {fine['agreed_from_front']}: "
        + ("consistent with it." if holds else "not the one more peak per decade it "
           "describes."))
    return claim


def robustness_summary(s: dict, robustness, chain) -> dict:
    """What can move alpha and beta: the analysis choices (the systematic uncertainty's
    list) and k at fixed times in seconds, where the fit window covers a different range
    of omega t; and the scale invariance in delta0, measured on one run.

    Args:
        s: the summary so far (alpha and beta with their ``sys_by_choice``).
        robustness: the sweep store of the k sweep and the delta0 check.
        chain: the main run's chain configuration.

    Returns:
        The robustness section of the summary.
    """
    from .plan import INVARIANCE_DELTA0

    choices = [{"choice": name, "alpha": s["alpha"]["sys_by_choice"].get(name),
                "beta": s["beta"]["sys_by_choice"].get(name)}
               for name in dict.fromkeys(list(s["alpha"]["sys_by_choice"])
                                         + list(s["beta"]["sys_by_choice"]))]
    rows, check = [], None
    omega = math.sqrt(1.0 / chain.mass)  # sqrt(k/m) per sqrt(k) [rad/s per sqrt(N/m)]
    for i in range(robustness.sizes["point"]):
        p = robustness.isel(point=i)
        k, d0 = float(p.chain_stiffness), float(p.chain_delta0)
        t_end = float(p.run_t_end)
        row = {"stiffness_N_per_m": k, "delta0_m": d0, "n": int(p.chain_n),
               "dt_s": float(p.run_dt), "fit_window_s": [t_end / 14, t_end],
               "omega_t_range": [omega * math.sqrt(k) * t_end / 14,
                                 omega * math.sqrt(k) * t_end],
               "alpha": float(p.alpha), "alpha_stat": float(p.alpha_stderr),
               "beta": float(p.beta), "beta_stat": float(p.beta_stderr),
               "status": str(p.status.values)}
        if d0 == INVARIANCE_DELTA0:
            check = row
        else:
            rows.append(row)
    rows.sort(key=lambda r: r["stiffness_N_per_m"])
    reference = next((r for r in rows if r["stiffness_N_per_m"] == PAPER_K), None)
    invariance = None
    if check is not None and reference is not None:
        invariance = {"delta0_m": check["delta0_m"],
                      "alpha_difference": abs(check["alpha"] - reference["alpha"]),
                      "beta_difference": abs(check["beta"] - reference["beta"])}
    note = ("With F = k delta theta(delta) the model is exactly scale invariant, "
            "u(t; k, delta0) = delta0 U(t sqrt(k/m)): delta0 changes no exponent, and k only "
            "rescales time.")
    if invariance:
        note += (f" Measured: delta0 = {invariance['delta0_m'] * 1e3:g} mm against 0.5 mm "
                 f"moves alpha by {invariance['alpha_difference']:.1e} and beta by "
                 f"{invariance['beta_difference']:.1e}.")
    note += (" So the k sweep keeps the times in seconds (the paper's fit window "
             "[1e-3, 1.4e-2] s at full size): a stiffer chain covers a later range of "
             "omega t, which shows how the exponents approach Hinch's 1/6 and 1/3.")
    return {"paper": {"alpha": PAPER["alpha"], "beta": PAPER["beta"]},
            "hinch": {"alpha": 1 / 6, "beta": 1 / 3},
            "headline": {"alpha": s["alpha"]["ours"], "beta": s["beta"]["ours"]},
            "choices": choices, "by_stiffness": rows, "invariance": invariance,
            "unit": "1", "store": "data/robustness.zarr (granchain sweep-summary)",
            "note": note}
