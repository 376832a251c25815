"""``granchain reproduce --quick`` end to end, and the order its runs start in."""

import json
import subprocess
import sys

from granchain import figures

KEYS = ("sound_speed", "front_speed", "alpha", "beta", "v_f", "energy_error",
        "secondary_peaks", "events_peaks", "integrator_study", "robustness")


def test_reproduce_quick_writes_every_figure_the_summary_and_the_report(tmp_path):
    out = tmp_path / "paper"
    p = subprocess.run([sys.executable, "-m", "granchain.cli", "reproduce", "--out", str(out),
                        "--quick"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    for key in KEYS:
        assert key in summary, key
    for key in ("alpha", "beta", "v_f"):
        assert {"paper", "ours", "unit", "stderr"} <= set(summary[key])
    for entry in summary["front_speed"].values():
        assert {"paper", "ours", "unit", "resolution", "line_fit"} <= set(entry)
        fit = entry["line_fit"]  # the stated uncertainty covers its listed choices
        assert fit["sys_by_choice"] and fit["stat"] > fit["ols_stderr"]
        assert all(abs(v - fit["ours"]) <= fit["sys"] for v in fit["sys_by_choice"].values())
    html = (out / "report.html").read_text()
    for n in range(1, 8):
        assert (out / "figures" / f"fig{n}.png").stat().st_size > 5000
        assert (out / "figures" / f"fig{n}.pdf").stat().st_size > 1000
    for module in figures.FIGURES:
        assert f"figures/{module.NAME}.png" in html
        assert (out / "figures" / f"{module.NAME}.png").exists()
    assert "http" not in html.replace("https://", "").split("<body>")[0]  # no remote assets
    assert (out / "data" / "main.nc").exists()
    # physics sanity at quick size: exponents near the paper's
    assert abs(summary["alpha"]["ours"] - 1 / 6) < 0.02
    assert abs(summary["beta"]["ours"] - 1 / 3) < 0.03
    # the width exponent does not hinge on the front threshold (1e-1 ... 1e-4)
    betas = [v["beta"] for v in summary["beta"]["by_threshold"].values()]
    assert len(betas) == 4 and max(betas) - min(betas) < 0.03
    # one beta per definition: the run's own threshold gives the headline value
    own = summary["beta"]["by_threshold"][f"{summary['beta']['front_threshold']:g}"]
    assert own["beta"] == summary["beta"]["ours"] and own["shift"] == 0.0
    # the stated systematic uncertainty covers every listed analysis choice
    for key in ("alpha", "beta"):
        e = summary[key]
        assert e["sys_by_choice"] and e["stat"] > e["ols_stderr"]
        assert all(abs(v - e["ours"]) <= e["sys"] for v in e["sys_by_choice"].values())
    # so does v_f's, and no choice sits on the collapse search's bounds (c_s +- 3 %)
    vf = summary["v_f"]
    assert len(vf["sys_by_choice"]) == 5 and vf["sys"] > 0
    assert all(abs(v - vf["ours"]) <= vf["sys"] for v in vf["sys_by_choice"].values())
    assert all(abs(v / vf["sound_speed"] - 1) < 0.029 for v in vf["sys_by_choice"].values())
    centroid = vf["centroid_line_fit"]  # the paper's centre of mass, as a line fit
    assert centroid["ours"] == vf["centroid_speed"] and centroid["stat"] > 0
    assert all(abs(v - centroid["ours"]) <= centroid["sys"]
               for v in centroid["sys_by_choice"].values())
    # fig2 marks what the text counts, and says why the next peaks are not counted
    peaks = summary["secondary_peaks"]
    counted = [c for c in peaks["checked"] if c["counted"]]
    assert len(counted) == peaks["ours"]["agreed_from_front"] == len(peaks["resolved"])
    assert [c["bead"] for c in counted] == [p["bead"] for p in peaks["resolved"]]
    assert all(c["reason"] for c in peaks["checked"] if not c["counted"])
    assert len(peaks["checked"]) > len(counted)
    assert peaks["paper_claim"]["paper_quote"] in html.replace("&#x27;", "'")
    # with every switch located: at least the fixed-step count, energy at order ~8, and
    # a positive Lyapunov exponent beyond its uncertainty
    events = summary["events_peaks"]
    assert events["counted"] >= peaks["ours"]["agreed_from_front"]
    assert events["energy_orders"] and min(events["energy_orders"]) > 7
    lyap = events["lyapunov"]
    assert lyap["exponent"] > 2 * lyap["stat"] + lyap["sys"] > 0
    assert "every contact switch located" in html
    # fig_peaks_events marks the next peaks too, and the text says why the first is out
    # (at quick size the chaos has not reached the peaks yet: every one agrees)
    finest = min(r["dt_s"] for r in events["by_dt"])
    raw = next(r["raw"] for r in events["by_dt"] if r["dt_s"] == finest)
    assert len(events["next"]) == min(raw - events["counted"], 3)
    assert all(p["reason"] for p in events["next"])
    assert (f"next visible peak (bead {events['next'][0]['bead']}) is not counted" in html
            if events["next"] else "Every peak this run shows agrees" in html)
    # a second run reuses every finished simulation
    p2 = subprocess.run([sys.executable, "-m", "granchain.cli", "reproduce", "--out", str(out),
                         "--quick"], capture_output=True, text=True, timeout=600)
    assert p2.returncode == 0 and "reused" in p2.stderr


def test_each_kernel_is_compiled_by_the_first_runs_and_once():
    from granchain.reproduce import execute, plan

    runs = sorted(plan.build(quick=False).runs, key=execute.cost, reverse=True)
    ordered = execute.each_kernel_first(runs)
    keys = [execute.kernel_key(s) for s in ordered]
    distinct = len(set(keys))
    assert sorted(s.name for s in ordered) == sorted(s.name for s in runs)
    assert distinct >= 6  # three integrators on two laws, and the events integrator
    assert len(set(keys[:distinct])) == distinct  # the first runs: one of each kernel
    # the longest of each kind leads it, and the rest keep the longest-first order
    assert ordered[0] == runs[0]
    rest = ordered[distinct:]
    assert rest == [s for s in runs if s in rest]


def _lyapunov_pid(plan, path):
    import os

    return os.getpid()


def test_the_lyapunov_estimate_runs_beside_the_sweep_only_with_two_workers(monkeypatch,
                                                                          tmp_path):
    # with --workers 1 reproduce keeps to one process: the estimate then runs after the
    # sweep, in it; with 2 in a process of its own, started before the runs are read back
    import os

    import granchain.reproduce as rp
    from granchain.reproduce import execute
    from granchain.reproduce.plan import quick_plan

    events = []
    monkeypatch.setattr(rp, "lyapunov_of", _lyapunov_pid)
    monkeypatch.setattr(execute, "load_runs", lambda runs, d: events.append("read") or {})
    monkeypatch.setattr(rp, "_robustness", lambda *a: events.append("sweep") or "ds")
    for workers in (1, 2):
        events.clear()
        ran, robustness, pid = rp._after_the_runs(quick_plan(), tmp_path, workers, False,
                                                  events.append)
        assert (ran, robustness) == ({}, "ds")
        assert (pid == os.getpid()) == (workers == 1), (workers, pid)
        lyapunov = [e for e in events if e.startswith("Lyapunov")]
        assert len(lyapunov) == 1
        order = ["read", "sweep", lyapunov[0]] if workers == 1 else [lyapunov[0], "read",
                                                                     "sweep"]
        assert events == order, events
