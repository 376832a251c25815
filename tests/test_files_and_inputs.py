"""No file lost, no checkpoint or store trusted blindly, no input that crashes: each test
here reproduces one way the previous code lost data or crashed."""

import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import granchain as gc
from granchain.checkpoint import checkpoint_digest
from granchain.cli import app
from granchain.files import WriterLock, remove_stale_temporaries
from granchain.integrate import Simulation

CLI = [sys.executable, "-m", "granchain.cli"]
SMALL = "[chain]\nn = 60\n[run]\nt_end = 1e-4\nintegrator = \"verlet\"\n"
runner = CliRunner()


def invoke(*args):
    result = runner.invoke(app, [str(a) for a in args])
    lines = [line for line in result.output.splitlines() if line.strip()]
    return result.exit_code, lines


def one_line_error(code, lines, *words):
    assert code == 2, lines
    errors = [line for line in lines if line.startswith("granchain: error:")]
    assert len(errors) == 1 and not any("Traceback" in line for line in lines), lines
    for word in words:
        assert word in errors[0], (word, errors[0])
    return errors[0]


@pytest.fixture
def small(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("small.toml").write_text(SMALL)
    return tmp_path


def interrupted_checkpoint(path: Path, out: Path | None = None) -> Simulation:
    """A checkpoint of a run stopped half-way, as Ctrl-C leaves it."""
    sim = Simulation(gc.Chain(n=60), gc.Run(t_end=1e-4, integrator="verlet",
                                            snapshots=[5e-5, 1e-4]))
    sim.out = None if out is None else str(out)
    real = sim._record

    def stop_half_way(step):
        real(step)
        if step >= 5000:
            raise KeyboardInterrupt

    sim._record = stop_half_way
    assert sim.advance(checkpoint=path) == "interrupted"
    return sim


# -- 1-3: nothing deleted or replaced that the run did not create

def test_the_checkpoint_may_not_be_the_result_or_any_existing_file(small):
    code, lines = invoke("run", "small.toml", "-q", "--out", "same.nc", "--checkpoint",
                         "same.nc")
    one_line_error(code, lines, "same file")
    Path("cfg.toml").write_text("precious")
    code, lines = invoke("run", "small.toml", "-q", "--out", "a.nc", "--checkpoint",
                         "cfg.toml")
    one_line_error(code, lines, "cfg.toml", "--force")
    assert Path("cfg.toml").read_text() == "precious" and not Path("a.nc").exists()
    interrupted_checkpoint(Path("S.ck"), out=Path("S.nc"))
    code, lines = invoke("run", "--resume", "S.ck", "--out", "S.ck", "-q")
    one_line_error(code, lines, "checkpoint being resumed")
    assert Path("S.ck").exists()


def test_a_new_run_leaves_another_runs_checkpoint_alone(small):
    interrupted_checkpoint(Path("A.nc.checkpoint"), out=small / "A.nc")
    before = Path("A.nc.checkpoint").read_bytes()
    code, lines = invoke("run", "small.toml", "-q", "--out", "A.nc")
    one_line_error(code, lines, "of another run", "granchain run --resume A.nc.checkpoint")
    assert Path("A.nc.checkpoint").read_bytes() == before
    code, lines = invoke("run", "--resume", "A.nc.checkpoint", "-q")  # the printed command
    assert code == 0, lines
    assert gc.load("A.nc").status == "completed" and not Path("A.nc.checkpoint").exists()


def test_a_second_run_to_the_same_output_is_refused_while_the_first_writes(small):
    with WriterLock(small / "A.nc"):
        code, lines = invoke("run", "small.toml", "-q", "--out", "A.nc")
        one_line_error(code, lines, "another granchain run", f"pid {os.getpid()}")
    assert not Path("A.nc").exists()
    code, lines = invoke("run", "small.toml", "-q", "--out", "A.nc")  # the lock is gone
    assert code == 0 and sorted(p.name for p in small.iterdir()) == ["A.nc", "small.toml"]


def test_a_lock_survives_its_file_being_replaced(tmp_path):
    first = WriterLock(tmp_path / "x.nc").acquire()
    first.release()
    again = WriterLock(tmp_path / "x.nc").acquire()
    with pytest.raises(WriterLock.Locked):
        WriterLock(tmp_path / "x.nc").acquire()
    again.release()
    assert list(tmp_path.iterdir()) == []


def test_resume_does_not_overwrite_without_force_and_ignores_the_stored_path(small):
    interrupted_checkpoint(Path("B.ck"), out=small / "B.nc")
    Path("precious.nc").write_text("precious")
    code, lines = invoke("run", "--resume", "B.ck", "--out", "precious.nc", "-q")
    one_line_error(code, lines, "precious.nc", "--force")
    assert Path("precious.nc").read_text() == "precious"
    # a crafted checkpoint that names an existing file as its result
    Path("victim.txt").write_text("victim")
    with np.load("B.ck") as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(bytes(arrays["meta"]).decode())
    meta["out"] = str(small / "victim.txt")
    arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    arrays["sha256"] = np.frombuffer(checkpoint_digest(arrays).encode(), dtype=np.uint8)
    with open("crafted.ck", "wb") as fh:
        np.savez(fh, **arrays)
    Path(".victim.txt.user.tmp").write_text("a user's file")
    code, lines = invoke("run", "--resume", "crafted.ck", "-q")
    one_line_error(code, lines, "victim.txt", "--force")
    assert Path("victim.txt").read_text() == "victim"
    assert Path(".victim.txt.user.tmp").read_text() == "a user's file"
    code, lines = invoke("run", "--resume", "B.ck", "--out", "precious.nc", "-q", "--force")
    assert code == 0 and gc.load("precious.nc").status == "completed"


def test_only_temporaries_of_dead_granchain_processes_are_removed(tmp_path):
    dead = subprocess.Popen(["true"])
    dead.wait()
    target = tmp_path / "r.nc"
    names = [f".r.nc.granchain-{dead.pid}-abc.tmp", f".r.nc.granchain-{os.getpid()}-abc.tmp",
             ".r.nc.other.tmp", ".r.nc.granchain-x-abc.tmp"]
    for name in names:
        (tmp_path / name).write_text("x")
    assert remove_stale_temporaries(target) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names[1:])


# -- 4: a signal or SIGKILL during the final write

SAVE_HOOK = """
import os, signal, sys
from pathlib import Path
import granchain.result
real = granchain.result._write_netcdf
def write_netcdf(data, path, encoding):
    real(data, path, encoding)
    if Path(path).name.startswith(".r.nc."):  # the result's temporary, written
        os.kill(os.getpid(), signal.{sig})
        if signal.{sig} == signal.SIGKILL:
            time.sleep(60)
import time
granchain.result._write_netcdf = write_netcdf
from granchain.cli import main
sys.argv = ["granchain"] + sys.argv[1:]
main()
"""
LONG = ["--set", "chain.n=400", "--set", "run.t_end=4e-3", "--set", "run.integrator=rk4",
        "-q", "--checkpoint-every", "0"]


@pytest.fixture(scope="module")
def reference_r(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "r.nc"
    assert subprocess.run(CLI + ["run", *LONG, "--out", str(out)]).returncode == 0
    return gc.load(out).data


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_during_the_final_write_leaves_the_result_complete(tmp_path, sig,
                                                                     reference_r):
    script = tmp_path / "hook.py"
    script.write_text(SAVE_HOOK.replace("{sig}", sig))
    p = subprocess.run([sys.executable, str(script), "run", *LONG, "--out", "r.nc"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert p.returncode == 130, p.stderr
    assert "result is complete" in p.stderr and "Traceback" not in p.stderr
    res = gc.load(tmp_path / "r.nc")
    assert res.status == "completed"
    np.testing.assert_array_equal(res.data.u.values, reference_r.u.values)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hook.py", "r.nc"]


def test_sigkill_during_the_final_write_resumes_to_the_same_result(tmp_path, reference_r):
    script = tmp_path / "hook.py"
    script.write_text(SAVE_HOOK.replace("{sig}", "SIGKILL"))
    p = subprocess.run([sys.executable, str(script), "run", *LONG, "--out", "r.nc"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == -signal.SIGKILL
    assert not (tmp_path / "r.nc").exists() and (tmp_path / "r.nc.checkpoint").exists()
    p = subprocess.run(CLI + ["run", "--resume", "r.nc.checkpoint", "-q"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    res = gc.load(tmp_path / "r.nc").data
    for name in reference_r.data_vars:
        np.testing.assert_array_equal(res[name].values, reference_r[name].values, name)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hook.py", "r.nc"]


# -- 5: a checkpoint that cannot be written; output paths checked before the run

def test_a_failing_checkpoint_write_warns_once_and_the_run_completes(small, monkeypatch):
    def refuse(self, path, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Simulation, "save_checkpoint", refuse)
    code, lines = invoke("run", "small.toml", "-q", "--out", "a.nc", "--checkpoint-every", "0")
    assert code == 0, lines
    warnings = [line for line in lines if "warning" in line]
    assert len(warnings) == 1 and "Permission denied" in warnings[0], lines
    assert gc.load("a.nc").status == "completed"


def test_output_paths_are_checked_before_the_run(small, monkeypatch):
    def no_run(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(Simulation, "__init__", no_run)
    Path("d").mkdir()
    one_line_error(*invoke("run", "small.toml", "-q", "--out", "d", "--force"), "directory")
    one_line_error(*invoke("run", "small.toml", "-q", "--out", "small.toml/x.nc"),
                   "not a directory")
    one_line_error(*invoke("run", "small.toml", "-q", "--out", "missing/x.nc"),
                   "does not exist")


# -- 6: a checkpoint is untrusted input

def _mutations():
    names = st.sampled_from(["y", "work", "obs", "samples", "snap_t", "snap_u", "snap_v",
                             "contact_t", "contacts", "meta", "sha256", "u_initial",
                             "v_initial"])
    meta_keys = st.sampled_from(["step", "active", "n_samples", "window_threshold",
                                 "bead_steps", "run_s", "compile_s", "out", "run_id",
                                 "config", "format_version", "kernel_digest"])
    values = st.one_of(st.integers(-10**6, 10**12), st.floats(allow_nan=True),
                       st.booleans(), st.none(), st.text(max_size=5),
                       st.lists(st.integers(), max_size=2), st.just({"chain": 1}))
    return st.one_of(
        st.tuples(st.just("drop"), names), st.tuples(st.just("extra"), st.text(min_size=1,
                                                                                max_size=8)),
        st.tuples(st.just("dtype"), names, st.sampled_from(["float32", "int64", "int8"])),
        st.tuples(st.just("truncate"), names, st.integers(0, 3)),
        st.tuples(st.just("reshape"), names),
        st.tuples(st.just("value"), names, st.sampled_from([np.nan, np.inf, -1.0, 1e300])),
        st.tuples(st.just("meta"), meta_keys, values),
        st.tuples(st.just("meta_drop"), meta_keys),
        st.tuples(st.just("rewind"), st.integers(-20000, 20000)))


def _mutate(arrays, mutation):
    arrays = dict(arrays)
    kind = mutation[0]
    meta = json.loads(bytes(arrays["meta"]).decode())
    if kind == "drop":
        arrays.pop(mutation[1])
    elif kind == "extra":
        arrays["x" + "".join(c for c in mutation[1] if c.isalnum())] = np.arange(3.0)
    elif kind == "dtype":
        with np.errstate(all="ignore"):
            arrays[mutation[1]] = arrays[mutation[1]].astype(mutation[2])
    elif kind == "truncate":
        a = arrays[mutation[1]]
        arrays[mutation[1]] = a.reshape(-1)[:mutation[2]] if a.ndim == 1 else a[:mutation[2]]
    elif kind == "reshape":
        arrays[mutation[1]] = arrays[mutation[1]].reshape(-1)[None, None]
    elif kind == "value":
        a = arrays[mutation[1]].copy()
        if a.size and a.dtype.kind == "f":
            a.reshape(-1)[a.size // 2] = mutation[2]
        arrays[mutation[1]] = a
    elif kind in ("meta", "meta_drop", "rewind"):
        if kind == "meta":
            meta[mutation[1]] = mutation[2]
        elif kind == "meta_drop":
            meta.pop(mutation[1])
        else:
            meta["step"] = meta["step"] + mutation[1]
        arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    return arrays


@pytest.fixture(scope="module")
def valid_checkpoint(tmp_path_factory):
    path = tmp_path_factory.mktemp("ck") / "valid.ck"
    sim = interrupted_checkpoint(path)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    reference = Simulation.from_checkpoint(path)
    reference.advance()
    return arrays, reference.result().data, sim.run_id


@settings(max_examples=120, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(mutation=_mutations(), rehash=st.booleans())
def test_fuzzed_checkpoints_are_refused_in_one_line_or_resume_correctly(
        tmp_path, valid_checkpoint, mutation, rehash):
    """The digest refuses any damage; a checkpoint deliberately signed anew (``rehash``)
    is checked field by field, so that it cannot crash the resumed run: its state is then
    another valid run's, and must run to a result with a status."""
    arrays, reference, _ = valid_checkpoint
    mutated = _mutate(arrays, mutation)
    unchanged = set(mutated) == set(arrays) and all(
        mutated[k].dtype == arrays[k].dtype and np.array_equal(mutated[k], arrays[k],
                                                               equal_nan=True)
        for k in arrays)
    if rehash and "sha256" in mutated and mutation[0] != "dtype":
        mutated["sha256"] = np.frombuffer(checkpoint_digest(mutated).encode(), dtype=np.uint8)
    path = tmp_path / f"m{abs(hash(repr(mutation))) % 10**9}.ck"
    with open(path, "wb") as fh:
        np.savez(fh, **mutated)
    try:
        sim = Simulation.from_checkpoint(path)
    except gc.ConfigError as err:
        message = str(err)
        assert "\n" not in message and len(message) < 400, message
        return
    assert unchanged or rehash, mutation  # damage never passes the digest
    sim.advance()
    result = sim.result()
    assert result.status in ("completed", "failed")
    result.save(tmp_path / "r.nc")
    if unchanged:
        for name in reference.data_vars:
            np.testing.assert_array_equal(result.data[name].values, reference[name].values,
                                          name)


def test_a_fuzzed_checkpoint_through_the_cli_exits_2_in_one_line(tmp_path, valid_checkpoint):
    arrays, _, _ = valid_checkpoint
    for mutation in (("rewind", -3000), ("truncate", "obs", 2), ("truncate", "work", 0),
                     ("meta", "step", -5), ("value", "y", np.nan)):
        mutated = _mutate(arrays, mutation)
        mutated["sha256"] = np.frombuffer(checkpoint_digest(mutated).encode(), dtype=np.uint8)
        path = tmp_path / "bad.ck"
        with open(path, "wb") as fh:
            np.savez(fh, **mutated)
        p = subprocess.run(CLI + ["run", "--resume", str(path), "--out",
                                  str(tmp_path / "o.nc"), "-q"], capture_output=True,
                           text=True)
        assert p.returncode == 2, (mutation, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "corrupt" in p.stderr, p.stderr
        assert not (tmp_path / "o.nc").exists()


# -- 8: kernel caches that cannot be written

def test_an_unusable_numba_cache_dir_still_gets_the_digest_folder(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    code = ("import granchain._kernels as k; from granchain._kernels import steppers;"
            "print(steppers.run_segment._cache._cache_path); print(k.kernel_cache_dir("
            "base=k.user_cache_base()))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={**os.environ, "NUMBA_CACHE_DIR": str(blocker)})
    assert p.returncode == 0, p.stderr
    used, digest_folder = p.stdout.split()
    assert used == digest_folder  # the next candidate's digest folder, never numba's own
    assert len(p.stderr.strip().splitlines()) == 1 and "cannot be written" in p.stderr


def test_without_any_writable_cache_the_kernels_compile_and_run(tmp_path):
    # a read-only install with an unwritable HOME: every directory but the temporary one
    # refuses files (root ignores permission bits, so the refusal is simulated)
    code = textwrap.dedent(f"""
        import tempfile
        real = tempfile.TemporaryFile
        def refuse(*args, dir=None, **kwargs):
            if dir is not None and not str(dir).startswith({str(tmp_path)!r}):
                raise PermissionError(13, "Permission denied")
            return real(*args, dir=dir, **kwargs)
        tempfile.TemporaryFile = refuse
        tempfile.tempdir = {str(tmp_path)!r}
        import granchain as gc
        print(gc.simulate(gc.Chain(n=20), t_end=1e-5, integrator="verlet").status)
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0 and p.stdout.strip() == "completed", p.stderr[-3000:]
    assert len(p.stderr.strip().splitlines()) == 1 and "compile in every" in p.stderr
    assert not list(tmp_path.glob("granchain-kernels-*"))  # removed at exit


# -- 9-12: input that was accepted, or crashed

@pytest.mark.parametrize("bad, words", [
    ("run.t_end=true", ["run.t_end", "valid number"]),
    ("chain.stiffness=true", ["chain.stiffness", "valid number"]),
    ("chain.stiffness='1e7'", ["chain.stiffness", "valid number"]),
    ("run.dt=5e-324", ["run.dt", "2^53"]),
    ("run.dt=1e-300", ["run.dt", "2^53"]),
    ("chain.radius=1e110", ["chain.radius", "mass"]),
    ("chain.stiffness=1.7e308", ["chain.stiffness", "omega_max"]),
    ("run.sample_every=1", ["run.sample_every", "t_end"]),
    ("run.t_end=1.00000003e-4", ["run.t_end", "multiple of dt"]),
    ("run.sample_every=3e-7", ["run.sample_every", "does not divide"]),
])
def test_values_that_were_accepted_or_crashed_give_one_line(small, bad, words):
    one_line_error(*invoke("run", "small.toml", "-q", "--out", "o.nc", "--set", bad), *words)
    assert not Path("o.nc").exists()


def test_a_vanishing_mass_gives_one_line(small):
    one_line_error(*invoke("run", "-q", "--out", "o.nc", "--set", "chain.radius=1e-300",
                           "--set", "chain.delta0=0"), "chain.radius", "mass")


def test_integral_floats_are_still_integers():
    assert gc.Chain(n=1500.0).n == 1500 and isinstance(gc.Chain(n=1e3).n, int)


def test_deep_nesting_and_huge_values_give_short_lines(small):
    Path("deep.toml").write_text("[run]\nsnapshots = " + "[" * 5000 + "]" * 5000 + "\n")
    one_line_error(*invoke("run", "deep.toml", "-q"), "nested too deeply")
    Path("inline.toml").write_text("x = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n")
    one_line_error(*invoke("run", "inline.toml", "-q"), "nested too deeply")
    Path("huge.toml").write_text('[chain]\nstiffness = "' + "x" * 10_000_000 + '"\n')
    message = one_line_error(*invoke("run", "huge.toml", "-q"), "chain.stiffness")
    assert len(message) < 300 and "10000002 characters" in message
    Path("huge_key.toml").write_text("[chain]\n" + "k" * 1_000_000 + " = 1\n")
    assert len(one_line_error(*invoke("run", "huge_key.toml", "-q"))) < 600


# -- 13: foreign NetCDF files

def test_a_foreign_netcdf_file_is_refused_by_load_and_by_reproduce(tmp_path):
    import xarray as xr

    foreign = tmp_path / "paper" / "data" / "main.nc"
    foreign.parent.mkdir(parents=True)
    xr.Dataset({"x": ("t", np.arange(3.0))}, attrs={"title": "not ours"}).to_netcdf(
        foreign, engine="h5netcdf")
    before = foreign.read_bytes()
    with pytest.raises(gc.ConfigError, match="not a granchain result"):
        gc.load(foreign)
    (tmp_path / "paper" / ".granchain-reproduce").write_text("")
    code, lines = invoke("reproduce", "--out", tmp_path / "paper", "--quick")
    one_line_error(code, lines, "main.nc", "not a granchain result", "--force")
    assert foreign.read_bytes() == before
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "report.html").write_text("my report")
    one_line_error(*invoke("reproduce", "--out", tmp_path / "mine", "--quick"),
                   "holds no granchain reproduction")
    assert (tmp_path / "mine" / "report.html").read_text() == "my report"


def test_a_checkpoint_of_the_previous_format_is_refused_by_its_version(tmp_path,
                                                                        valid_checkpoint):
    arrays, _, _ = valid_checkpoint
    meta = json.loads(bytes(arrays["meta"]).decode())
    old = dict(meta, format_version=12)  # format 12: no per-contact dissipation
    mutated = {name: a for name, a in arrays.items() if name != "per_contact"}
    mutated["meta"] = np.frombuffer(json.dumps(old).encode(), dtype=np.uint8)
    with open(tmp_path / "old.ck", "wb") as fh:
        np.savez(fh, **mutated)
    with pytest.raises(gc.ConfigError, match="format version 12; this granchain reads 13"):
        Simulation.from_checkpoint(tmp_path / "old.ck")


def test_a_second_copy_of_the_same_kernels_reuses_their_compiled_code(tmp_path):
    # two clones (or environments) of one version: the second compiles nothing
    import granchain

    source = Path(granchain.__file__).parent
    code = textwrap.dedent("""
        import sys
        sys.path.insert(0, sys.argv[1])
        import granchain as gc
        from granchain._kernels import forces, observe, steppers
        assert gc.__file__.startswith(sys.argv[1]), gc.__file__
        gc.simulate(gc.Chain(n=20), t_end=1e-5, integrator="verlet")
        kernels = [f for m in (forces, observe, steppers) for f in vars(m).values()
                   if hasattr(f, "stats") and hasattr(f, "_cache")]
        print(sum(sum(f.stats.cache_misses.values()) for f in kernels),
              sum(sum(f.stats.cache_hits.values()) for f in kernels))
    """)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}
    env.pop("NUMBA_CACHE_DIR", None)
    counts = []
    for copy in ("first", "second"):
        shutil.copytree(source, tmp_path / copy / "granchain",
                        ignore=shutil.ignore_patterns("__pycache__"))
        p = subprocess.run([sys.executable, "-c", code, str(tmp_path / copy)],
                           capture_output=True, text=True, env=env, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
        counts.append([int(x) for x in p.stdout.split()])
    (misses_first, _), (misses_second, hits_second) = counts
    assert misses_first > 0 and misses_second == 0 and hits_second > 0, counts
    assert len(list((tmp_path / "cache" / "granchain").iterdir())) == 1
