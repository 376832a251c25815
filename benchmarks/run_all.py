"""Run the benchmarks, record their headline figures, and write the current table.

Run: python benchmarks/run_all.py [--only kernels events ...] [--full] [--force]

Each script runs in its own process, one after another (a benchmark needs the machine to
itself), with the arguments listed in BENCHMARKS (shorter than the scripts' defaults;
``--full`` uses the defaults). The figures each script records (``_figures.figure``,
beside the lines it prints) go to ``benchmarks/results/<cpu>.json`` with the machine,
the versions, the commit, every command and its full output; the table between the
markers in ``benchmarks/README.md`` is then rewritten from that file. ``--only`` reruns
some scripts and keeps the others' entries. An existing results file is replaced only
with ``--force``. Scripts that cannot run here (no LAMMPS, no AVX-512) say so in their
entry.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
README = HERE / "README.md"
START, END = "<!-- run_all.py: table start -->", "<!-- run_all.py: table end -->"

#: script -> (what it compares, its arguments here, its arguments with --full: the
#: script's defaults and what the full comparison adds)
BENCHMARKS: dict[str, tuple[str, list[str], list[str]]] = {
    "kernels.py": ("ns per bead-step of each integrator, window off and on",
                   ["--steps", "50000", "--repeat", "3"], []),
    "vs_lammps.py": ("granchain against LAMMPS (gran/hooke) on the paper's chain",
                     ["--steps", "50000", "--repeat", "3"], ["--end-to-end"]),
    "vs_python.py": ("against a numpy script and scipy's solve_ivp",
                     ["--steps", "20000", "--repeat", "3"], []),
    "hertz.py": ("Hertz against bilinear, against LAMMPS (gran/hertz/history), the window",
                 ["--steps", "20000", "--repeat", "3"], []),
    "heterogeneous.py": ("dimers, tapers and disorder against the uniform chain; an ensemble",
                         ["--steps", "20000", "--repeat", "3", "--ensemble", "200"], []),
    "events.py": ("the events integrator against gear5 on the paper's run",
                  ["--repeat", "2"], []),
    "parallel.py": ("one long chain on 1 and 2 threads", ["--repeat", "3"], []),
    "scaling.py": ("cost against N at fixed time (the window), with snapshots",
                   ["--repeat", "1", "--snapshots"], []),
    "first_run.py": ("the default run with an empty, a warm and a shared kernel cache; "
                     "with --full also reproduce and validate --quick, cold then warm",
                     [], ["--reproduce", "--validate"]),
    "sweep.py": ("the robustness sweep, serial against a LocalCluster", [], []),
    "ensemble.py": ("a sweep task's cost beyond its run, batched or not", [], []),
    "energy_balance.py": ("the observed order of the energy balance with dissipation", [],
                          []),
    "cpu_tuning.py": ("512-bit vectors against numba's default (AVX-512 only)",
                      ["--repeat", "3"], []),
}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def host_cpu_name() -> str:
    from llvmlite import binding

    return binding.get_host_cpu_name()


def machine_slug(model: str, llvm: str) -> str:
    words = re.sub(r"\(R\)|\(TM\)|CPU|Processor|@.*$|\d+-Core", " ", model)
    slug = re.sub(r"[^a-z0-9]+", "-", words.lower()).strip("-")
    return f"{slug}-{llvm}" if llvm not in slug else slug


def commit() -> str:
    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()

    head = git("rev-parse", "--short=12", "HEAD") or "unknown"
    return head + ("+changes" if git("status", "--porcelain", "--untracked-files=no") else "")


def run_one(script: str, args: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "figures.json"
        env = {**os.environ, "GRANCHAIN_BENCHMARK_JSON": str(out)}
        command = ["python", f"benchmarks/{script}", *args]
        print(f"$ {' '.join(command)}", flush=True)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, str(HERE / script), *args], cwd=ROOT, env=env,
                           capture_output=True, text=True)
        wall = time.perf_counter() - t0
        figures = json.loads(out.read_text()) if out.exists() else []
    output = (p.stdout + p.stderr).strip()
    print(output[-4000:], flush=True)
    print(f"  [{wall:.0f} s, exit {p.returncode}, {len(figures)} figures]\n", flush=True)
    return {"script": script, "command": " ".join(command), "wall_s": round(wall, 1),
            "returncode": p.returncode, "commit": commit(), "date": now(),
            "figures": figures, "output": output[-20000:]}


def now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


def _value(fig: dict) -> str:
    v = fig["value"]
    if v is None:
        return "n/a"
    text = f"{v:.3g}" if abs(v) < 1e4 else f"{v:.3e}"
    return f"{text}{'x' if fig['unit'] == 'x' else ' ' + fig['unit'] if fig['unit'] else ''}"


def table(results: dict) -> str:
    commits = ", ".join(f"`{c}`" for c in dict.fromkeys(
        entry.get("commit", results["commit"]) for entry in results["benchmarks"]))
    lines = [f"Machine: {results['cpu']} (llvm `{results['llvm_cpu']}`, "
             f"{results['cores']} cores), {results['date'][:10]}, granchain "
             f"{results['granchain']} (measured at {commits}), Python {results['python']}, "
             f"numba {results['numba']}. From `benchmarks/results/{results['file']}`, "
             "written by `python benchmarks/run_all.py`.", "",
             "| script | figure | value | compared with | command |", "|---|---|---|---|---|"]
    for entry in results["benchmarks"]:
        if not entry["figures"]:
            reason = entry["output"].strip().splitlines()[-1:] or ["no output"]
            lines.append(f"| `{entry['script']}` | not run here: {reason[0][:120]} | | | "
                         f"`{entry['command']}` |")
        for j, fig in enumerate(entry["figures"]):
            lines.append(f"| {'`' + entry['script'] + '`' if j == 0 else ''} | {fig['name']} "
                         f"| {_value(fig)} | {fig['note']} | "
                         f"{'`' + entry['command'] + '`' if j == 0 else ''} |")
    return "\n".join(lines)


def write_readme_table(results: dict) -> None:
    text = README.read_text()
    if START not in text or END not in text:
        raise SystemExit(f"{README}: the markers {START} ... {END} are missing")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    README.write_text(f"{head}{START}\n{table(results)}\n{END}{tail}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", nargs="+", metavar="SCRIPT",
                    help="run only these (kernels or kernels.py ...), keep the others")
    ap.add_argument("--full", action="store_true", help="the scripts' own default lengths")
    ap.add_argument("--force", action="store_true", help="replace this machine's results")
    ap.add_argument("--no-readme", action="store_true", help="leave README.md as it is")
    args = ap.parse_args()

    import numba

    import granchain

    model, llvm = cpu_model(), host_cpu_name()
    path = HERE / "results" / f"{machine_slug(model, llvm)}.json"
    if path.exists() and not args.force:
        raise SystemExit(f"{path} exists: rerun with --force to replace it")
    only = [name if name.endswith(".py") else f"{name}.py" for name in args.only or []]
    unknown = [name for name in only if name not in BENCHMARKS]
    if unknown:
        raise SystemExit(f"unknown benchmark {unknown[0]}; allowed: {', '.join(BENCHMARKS)}")
    previous = json.loads(path.read_text())["benchmarks"] if only and path.exists() else []
    kept = {entry["script"]: entry for entry in previous}
    entries = []
    for script, (_, quick, full) in BENCHMARKS.items():
        if only and script not in only:
            if script in kept:
                entries.append(kept[script])
            continue
        entries.append(run_one(script, full if args.full else quick))
    results = {"cpu": model, "llvm_cpu": llvm, "cores": os.cpu_count(),
               "date": now(),
               "granchain": granchain.__version__, "commit": commit(),
               "python": platform.python_version(), "numba": numba.__version__,
               "file": path.name, "benchmarks": entries}
    path.parent.mkdir(exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(results, indent=1) + "\n")
    tmp.replace(path)
    print(f"wrote {path.relative_to(ROOT)}")
    if not args.no_readme:
        write_readme_table(results)
        print(f"rewrote the table in {README.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
