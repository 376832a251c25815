"""``granchain validate``: the verification page, its summary, and a failing case."""

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from granchain import validate
from granchain.cli import app
from granchain.validate import Case, run_validation


def test_quick_validation_passes_every_case_and_writes_the_page(tmp_path):
    out = tmp_path / "validation"
    p = subprocess.run([sys.executable, "-m", "granchain.cli", "validate", "--quick", "--out",
                        str(out)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["cases"] == len(validate.CASES) == summary["passed"]
    for name, entry in summary["results"].items():
        assert {"expected", "ours", "tolerance", "passed", "reference", "quantity"} <= set(entry)
        assert entry["passed"] and abs(entry["ours"] - entry["expected"]) <= entry["tolerance"]
        assert (out / "data" / f"{name}.npz").exists()
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(validate.CASES)
    assert "http" not in html.split("<body>")[0]  # self-contained


def _failing(quick):
    return Case("always_off", "a case that fails", "one number", "a test", 1.0, 2.0, 0.5)


def _passing(quick):
    return Case("always_on", "a case that passes", "one number", "a test", 1.0, 1.2, 0.5)


def test_a_failing_case_is_reported_and_exits_1(tmp_path, monkeypatch):
    cases = run_validation(tmp_path / "v", cases=(_passing, _failing), log=lambda m: None)
    assert [c.passed for c in cases] == [True, False]
    summary = json.loads((tmp_path / "v" / "summary.json").read_text())
    assert summary["passed"] == 1 and not summary["results"]["always_off"]["passed"]
    assert "FAIL" in (tmp_path / "v" / "report.html").read_text()
    monkeypatch.setattr(validate, "CASES", (_passing, _failing))
    result = CliRunner().invoke(app, ["validate", "--out", str(tmp_path / "v")])
    assert result.exit_code == 1
    assert "failed: always_off" in result.output


def test_validation_leaves_a_foreign_folder_alone(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    with pytest.raises(validate.ConfigError, match="not a granchain validation"):
        run_validation(tmp_path / "mine", cases=(_passing,), log=lambda m: None)
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["notes.txt"]


def test_cases_sharing_kernels_run_in_one_task_after_theirs():
    tasks = validate._tasks(validate.CASES)
    assert sorted(i for task in tasks for i in task) == list(range(len(validate.CASES)))
    names = [[validate.CASES[i].__name__ for i in task] for task in tasks]
    for follower, lead in validate.SAME_KERNELS_AS.items():
        task = next(t for t in names if follower in t)
        assert task.index(lead) < task.index(follower)


def test_cases_on_two_processes_are_reported_in_their_order(tmp_path):
    lines = []
    cases = run_validation(tmp_path / "v", cases=(_passing, _failing, _passing_late),
                           workers=2, log=lines.append)
    assert [c.name for c in cases] == ["always_on", "always_off", "also_on"]
    assert sorted(line.split()[0] for line in lines) == ["[1/3]", "[2/3]", "[3/3]"]
    summary = json.loads((tmp_path / "v" / "summary.json").read_text())
    assert list(summary["results"]) == ["always_on", "always_off", "also_on"]


def _passing_late(quick):
    import time

    time.sleep(0.2)
    return Case("also_on", "a case that passes", "one number", "a test", 1.0, 1.0, 0.5)


def test_ctrl_c_stops_a_validation_at_once_in_one_line(tmp_path):
    # the CLI on one quick case and three of a minute each: interrupted once the quick
    # one is reported, it must not wait for the others (running or queued)
    import os
    import signal
    import time

    code = """if True:
        import sys, time
        from granchain import cli, validate

        def quick_case(quick):
            return validate.Case("quick", "t", "q", "r", 1.0, 1.0, 0.5)

        def minute_case(quick):
            time.sleep(60)

        validate.CASES = (quick_case, minute_case, minute_case, minute_case)
        sys.argv = ["granchain", "validate", "--out", sys.argv[1]]
        cli.main()
    """
    # SIGINT restored in the child: a test process (an xdist worker) may ignore it, and
    # an ignored signal stays ignored in its children
    p = subprocess.Popen([sys.executable, "-c", code, str(tmp_path / "v")],
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    first = p.stderr.readline()
    assert first.startswith("[1/4] pass  quick"), first
    t0 = time.perf_counter()
    os.killpg(p.pid, signal.SIGINT)  # as Ctrl-C: the whole process group
    err = p.communicate(timeout=120)[1]
    assert p.returncode == 130
    assert time.perf_counter() - t0 < 20  # not after the minute cases
    assert err.strip().splitlines()[-1] == "granchain: validation interrupted; no report written"
    assert "Traceback" not in err and not (tmp_path / "v" / "report.html").exists()


@pytest.mark.parametrize("command", ["validate", "reproduce"])
def test_workers_below_one_is_refused_in_one_line_and_writes_nothing(command, tmp_path):
    p = subprocess.run([sys.executable, "-m", "granchain.cli", command, "--workers", "0",
                        "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip().splitlines() == [
        "granchain: error: invalid --workers = 0; allowed: an integer >= 1"]
    assert not (tmp_path / "out").exists()
