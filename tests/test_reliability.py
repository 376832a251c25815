"""Runs that survive interruption, faults that are reported, input that is refused."""

import contextlib
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

import granchain as gc
from granchain.cli import app
from granchain.integrate import Simulation

CLI = [sys.executable, "-m", "granchain.cli"]
ARGS = ["--set", "chain.n=1500", "--set", "run.t_end=1.2e-2", "--set", "run.integrator=rk4",
        "--set", "run.record_contacts=true",
        "-q"]


def assert_same_variables(a, b):
    for var in a.data_vars:
        np.testing.assert_array_equal(a[var].values, b[var].values, err_msg=var)
    for coord in a.coords:
        np.testing.assert_array_equal(a[coord].values, b[coord].values, err_msg=coord)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The result of the CLI run of ARGS, uninterrupted."""
    ref = tmp_path_factory.mktemp("reference") / "ref.nc"
    assert subprocess.run(CLI + ["run", *ARGS, "--out", str(ref)]).returncode == 0
    return gc.load(ref).data


def test_killed_runs_resume_to_the_bit_identical_result(tmp_path, uninterrupted):
    out, ckpt = tmp_path / "run.nc", tmp_path / "run.ckpt"
    rng = random.Random(7)
    kills = 0
    cmd = CLI + ["run", *ARGS, "--out", str(out), "--checkpoint", str(ckpt),
                 "--checkpoint-every", "0.2"]
    fresh = cmd
    for _ in range(20):  # three SIGKILLs at random moments, then let the last resume finish
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            proc.wait(timeout=rng.uniform(1.0, 3.0) if kills < 3 else 300)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            kills += 1
        if proc.returncode == 0:
            if kills == 3:
                break
            out.unlink()  # finished before the third kill (a fast machine): again
            kills, cmd = 0, fresh
            continue
        assert proc.returncode == -signal.SIGKILL  # never an error of its own
        if ckpt.exists():  # continue from the last complete checkpoint
            cmd = CLI + ["run", "--resume", str(ckpt), "-q", "--checkpoint-every", "0.2"]
    assert kills == 3 and proc.returncode == 0
    assert out.exists() and not ckpt.exists()
    assert_same_variables(gc.load(out).data, uninterrupted)
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_writes_a_checkpoint_and_says_how_to_resume(tmp_path, sig, uninterrupted):
    out = tmp_path / "run.nc"
    # SIGINT at its default in the child: a shell starts background jobs with it ignored,
    # and Python then installs no KeyboardInterrupt handler
    proc = subprocess.Popen(CLI + ["run", *ARGS, "--out", str(out)], stderr=subprocess.PIPE,
                            text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    # the header line comes once the kernels are compiled and the run starts: a signal
    # before that would land in imports or numba's cache loading, not in the run
    header = proc.stderr.readline()
    time.sleep(1.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    err = header + err
    assert proc.returncode == 130, err
    ckpt = tmp_path / "run.nc.checkpoint"
    assert ckpt.exists() and not out.exists()  # no half-written result
    assert f"granchain run --resume {ckpt}" in err and "Traceback" not in err
    p = subprocess.run(CLI + ["run", "--resume", str(ckpt), "-q"], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    assert gc.load(out).status == "completed" and not ckpt.exists()
    assert_same_variables(gc.load(out).data, uninterrupted)


def test_a_signal_as_a_segment_returns_leaves_a_consistent_checkpoint(tmp_path, monkeypatch):
    # Python raises KeyboardInterrupt where the main thread is when the signal arrives,
    # and during a run that is most often just after a compiled segment returns, before
    # its step count is recorded: signals must wait for the loop's own check
    from granchain._kernels import steppers

    chain = gc.Chain(n=300)
    run = gc.Run(t_end=1e-3, integrator="gear5", snapshots=[5e-4, 1e-3])
    reference = Simulation(chain, run)
    reference.advance()
    sim = Simulation(chain, run)
    real = steppers.run_segment

    def segment_then_signal(*args):
        out = real(*args)
        if out[0] > 0.4 * run.n_steps:
            os.kill(os.getpid(), signal.SIGINT)
        return out

    monkeypatch.setattr(steppers, "run_segment", segment_then_signal)
    # Python's own Ctrl-C handler, also where the suite runs as a background job (which
    # starts with SIGINT ignored, and an ignored signal stays ignored)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        assert sim.advance(checkpoint=tmp_path / "c.ckpt") == "interrupted"
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    finally:
        signal.signal(signal.SIGINT, previous)
    monkeypatch.undo()
    resumed = Simulation.from_checkpoint(tmp_path / "c.ckpt")
    assert 0.4 * run.n_steps < resumed.step_no < run.n_steps
    assert resumed.n_samples == resumed.step_no // resumed.stride + 1  # state and count agree
    resumed.advance()
    assert_same_variables(resumed.result().data, reference.result().data)


def test_checkpoint_round_trip_mid_run(interrupt_and_resume):
    chain = gc.Chain(n=300)
    run = gc.Run(t_end=1e-3, integrator="gear5", snapshots=[5e-4, 1e-3])
    reference = Simulation(chain, run)
    reference.advance()
    # interrupted after ~40 % of the steps, at a snapshot
    resumed = interrupt_and_resume(chain, run, 0.4)
    assert 0 < resumed.step_no < run.n_steps
    resumed.advance()
    assert_same_variables(resumed.result().data, reference.result().data)


@pytest.mark.parametrize("content", [b"", b"not a checkpoint", b"PK\x03\x04garbage"])
def test_corrupt_or_foreign_checkpoint_gives_a_clear_error(tmp_path, content):
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(content)
    p = subprocess.run(CLI + ["run", "--resume", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2 and "checkpoint" in p.stderr and "Traceback" not in p.stderr
    np.savez(tmp_path / "foreign.npz", x=np.arange(3))
    with pytest.raises(gc.ConfigError, match="not a readable granchain checkpoint"):
        Simulation.from_checkpoint(tmp_path / "foreign.npz")


def test_energy_drift_stops_the_run_and_the_partial_result_is_saved(tmp_path):
    out = tmp_path / "x.nc"
    p = subprocess.run(CLI + ["run", "--set", "chain.n=200", "--set", "run.t_end=1e-3",
                              "--set", "run.integrator=verlet", "--set",
                              "run.max_energy_error=1e-9", "--out", str(out), "-q"],
                       capture_output=True, text=True)
    assert p.returncode == 1
    res = gc.load(out)
    assert res.status == "failed"
    for word in ("relative energy error", "t = ", "step", "bead", "smaller dt"):
        assert word in res.message
    assert res.data.sizes["t"] < 10001  # stopped early


@pytest.mark.parametrize("integrator", ["verlet", "gear5"])
def test_an_energy_drift_message_names_the_fastest_bead(integrator):
    res = gc.simulate(gc.Chain(n=200), t_end=1e-3, integrator=integrator,
                      max_energy_error=1e-12, snapshots=[])
    assert res.status == "failed"
    fastest = int(res.data.front_index[-1])  # the bead of largest velocity when it stopped
    assert fastest > 0 and f"fastest bead {fastest};" in res.message


def test_non_finite_initial_state_is_refused():
    with pytest.raises(gc.ConfigError, match="finite"):
        gc.simulate(gc.Chain(n=3, left_end="free"), initial=([0, 0, 0], [np.nan, 0, 0]),
                    t_end=1e-6)


def test_same_configuration_gives_identical_results():
    kw = dict(t_end=5e-4, integrator="rk4", snapshots=[5e-4], record_contacts=True)
    a = gc.simulate(gc.Chain(n=200), **kw).data
    b = gc.simulate(gc.Chain(n=200), **kw).data
    assert_same_variables(a, b)


def test_a_run_too_large_for_memory_is_refused_with_the_estimate():
    huge = gc.Chain(n=2_000_000)
    with pytest.raises(gc.ConfigError, match="GiB of memory"):
        gc.simulate(huge, t_end=1e-4, snapshots=list(np.linspace(0, 1e-4, 2000)))


runner = CliRunner()


@st.composite
def valid_parameters(draw):
    n = draw(st.integers(2, 60))
    radius = draw(st.floats(1e-4, 1e-1))
    k = draw(st.floats(1e3, 1e9))
    rho = draw(st.floats(1e2, 2e4))
    r = draw(st.floats(0, 1))
    delta0 = draw(st.floats(0, 0.2)) * radius
    chain = gc.Chain(n=n, radius=radius, density=rho, stiffness=k, delta0=delta0,
                     traction_ratio=r)
    integrator = draw(st.sampled_from(["verlet", "rk4", "gear5"]))
    limit = gc.INTEGRATORS[integrator].stability / chain.omega_max
    dt = limit * draw(st.floats(0.001, 0.2))
    return chain, dict(dt=dt, t_end=dt * draw(st.integers(1, 300)), sample_every=dt,
                       integrator=integrator, snapshots=[])


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(valid_parameters())
def test_valid_random_configurations_run_or_stop_cleanly(params):
    chain, run = params
    res = gc.simulate(chain, **run)  # never an exception for a valid configuration
    if res.status == "failed":  # a coarse dt: the energy guard stopped it, and says so
        assert "relative energy error" in res.message
        assert float(res.data.energy_error[-1]) > res.run.max_energy_error
    else:
        assert res.status == "completed"
        assert float(res.data.energy_error.max()) <= res.run.max_energy_error


BAD_VALUES = st.sampled_from([
    "chain.n=1", "chain.n=0", "chain.n=-5", "chain.n=2.5", "chain.n=true", "chain.n='x'",
    "chain.radius=0", "chain.radius=-1e-3", "chain.radius=nan", "chain.radius=inf",
    "chain.density=0", "chain.stiffness=-1", "chain.delta0=-1e-4", "chain.delta0=0.5",
    "chain.traction_ratio=1.01", "chain.traction_ratio=-0.1", "chain.left_end='loose'",
    "chain.stiffnes=1", "chain.colour=1", "run.dt=0", "run.dt=1e-4", "run.dt=nan",
    "run.t_end=-1", "run.integrator='euler'", "run.snapshots=[-1.0]", "run.snapshots=5",
    "run.sample_every=1.5e-8", "run.sample_every=1e-9", "run.front_threshold=2",
    "run.max_energy_error=0", "run.contacts_first=0", "runn.dt=1", "chain=3", "x",
    "run.window='maybe'", "run.window_tolerance=-1e-20", "run.window_tolerance=1e-6",
    "run.window_tolerance=nan",
])


@settings(max_examples=60, deadline=None)
@given(BAD_VALUES, st.booleans())
def test_invalid_input_always_gives_one_clean_line_and_exit_2(bad, as_file):
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
        args = ["run", "--out", "o.nc", "-q"]
        if as_file and "=" in bad and "." in bad.split("=")[0]:
            section, rest = bad.split(".", 1)
            key, value = rest.split("=", 1)
            with open("c.toml", "w") as fh:
                fh.write(f"[{section}]\n{key} = {value}\n")
            args.insert(1, "c.toml")
        else:
            args += ["--set", bad]
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (bad, result.output)
        assert result.exception is None or isinstance(result.exception, SystemExit)
        lines = [line for line in result.output.strip().splitlines() if line]
        assert len(lines) == 1, result.output
        assert not os.path.exists("o.nc")


def test_a_full_disk_gives_a_clear_error_and_keeps_the_previous_file(tmp_path, monkeypatch):
    import errno

    import granchain.result

    out = tmp_path / "x.nc"
    gc.simulate(gc.Chain(n=20), t_end=1e-5).save(out)
    before = out.read_bytes()

    def no_space(data, path, encoding):
        with open(path, "wb") as fh:
            fh.write(b"partial")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(granchain.result, "_write_netcdf", no_space)
    result = runner.invoke(app, ["run", "--set", "chain.n=20", "--set", "run.t_end=1e-5",
                                 "--out", str(out), "--force", "-q"])
    assert result.exit_code == 2
    assert "No space left on device" in result.output
    assert out.read_bytes() == before  # the previous complete file is intact
    # no temporary left; the finished run kept in a checkpoint, to be written elsewhere
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.nc", "x.nc.checkpoint"]
    assert "granchain run --resume" in result.output
    monkeypatch.undo()
    other = tmp_path / "y.nc"
    result = runner.invoke(app, ["run", "--resume", str(out) + ".checkpoint", "--out",
                                 str(other), "-q"])
    assert result.exit_code == 0 and gc.load(other).status == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.nc", "y.nc"]


def test_an_ignored_signal_stays_ignored(monkeypatch):
    # a run started as a background job (SIGINT ignored) is not stopped by a SIGINT
    from granchain._kernels import steppers

    sim = Simulation(gc.Chain(n=100), gc.Run(t_end=2e-4, integrator="verlet"))
    real = steppers.run_segment

    def segment_then_signal(*args):
        os.kill(os.getpid(), signal.SIGINT)
        return real(*args)

    monkeypatch.setattr(steppers, "run_segment", segment_then_signal)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        assert sim.advance() == "completed"
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)
