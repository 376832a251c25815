"""Checkpoints: a run's complete state in one file, written atomically, read as untrusted.

A checkpoint is a NumPy ``.npz`` archive (no pickles) of named arrays: a JSON meta record
(format, version, run id, kernel digest, configuration, counters), the integrator's state
and scratch rows, everything recorded so far, a user's initial state and the switch log,
and a SHA-256 of all of them. Reading checks the digest, every array's presence, dtype,
shape and range, and their agreement with the checkpoint's own configuration, before any
of it reaches compiled code; a failure is a one-line :class:`ConfigError`. The driver
(:class:`granchain.integrate.Simulation`) saves and resumes through this module.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from ._kernels import KERNEL_DIGEST, steppers
from ._kernels.observe import FIELDS, N_FIELDS
from ._version import __version__
from .config import Chain, Config, Run, config_from_dict, shown
from .errors import ConfigError
from .files import atomic_write


def beads_digest(beads) -> str:
    """SHA-256 of the beads' masses and radii (what files may change under a run).

    Args:
        beads: the model's :class:`granchain.model.Beads`.
    """
    return hashlib.sha256(beads.masses.tobytes() + beads.radii.tobytes()).hexdigest()


CHECKPOINT_FORMAT = "granchain-checkpoint"
CHECKPOINT_VERSION = 13  # 2: Verlet state (u, v - dt/2 a); 3: Gear5 state predicted;
#                          4: Gear5 prediction in backward differences; 5: run id, kernel
#                          digest and a SHA-256 of the contents; 6: a user's initial state;
#                          7: sensors, wall force and maxima; 8: the work of a force
#                          pulse, the energy error's scale; 9: a digest of the beads;
#                          10: the dissipated energy (probe column 2, totals 2 and 3);
#                          11: its trapezoid's end correction (totals 4 to 8);
#                          12: the events integrator's switch log; 13: the energy each
#                          contact dissipated (per_contact)


CHECKPOINT_ARRAYS = {"meta": np.uint8, "sha256": np.uint8, "y": np.float64,
                     "work": np.float64, "obs": np.float64, "samples": np.float64,
                     "snap_t": np.float64, "snap_u": np.float64, "snap_v": np.float64,
                     "contact_t": np.float64, "contacts": np.int8, "u_initial": np.float64,
                     "v_initial": np.float64, "probe_values": np.float64,
                     "maxima": np.float64, "totals": np.float64, "event_log": np.float64,
                     "per_contact": np.float64}
CHECKPOINT_META = {"format": str, "format_version": int, "granchain_version": str,
                   "kernel_digest": str, "run_id": str, "config": dict, "step": int,
                   "active": int, "n_samples": int, "window_threshold": float,
                   "bead_steps": int, "run_s": float, "compile_s": float,
                   "out": (str, type(None)), "beads_sha256": str}


def checkpoint_digest(arrays: dict[str, np.ndarray]) -> str:
    """The digest a checkpoint stores of itself.

    Args:
        arrays: the checkpoint's named arrays (an array "sha256" among them is left out).

    Returns:
        The SHA-256 (hexadecimal) of their names, dtypes, shapes and bytes.
    """
    digest = hashlib.sha256()
    for name in sorted(arrays):
        if name == "sha256":
            continue
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        digest.update(a.tobytes())
    return digest.hexdigest()


def corrupt(path, why: str) -> ConfigError:
    """The error refusing a checkpoint, in one line.

    Args:
        path: the checkpoint.
        why: what is wrong with it.

    Returns:
        The :class:`~granchain.config.ConfigError` to raise.
    """
    return ConfigError(f"checkpoint '{path}' is corrupt or not granchain's: {why}")


def read_checkpoint(path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """Read a checkpoint as untrusted input: its structure and digest are checked (no
    pickles, exactly the expected arrays and fields, each of its type).

    Args:
        path: the checkpoint file.

    Returns:
        (meta, arrays): the meta record (a dict) and the named arrays.

    Raises:
        ConfigError: one line saying what is wrong with the file.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise ConfigError(f"checkpoint '{path}' does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"checkpoint '{path}' is a directory") from None
    except Exception:
        raise ConfigError(f"'{path}' is not a readable granchain checkpoint "
                          "(corrupt or another kind of file)") from None
    if not isinstance(arrays, dict) or "meta" not in arrays:
        raise ConfigError(f"'{path}' is not a readable granchain checkpoint "
                          "(corrupt or another kind of file)")
    missing = sorted(set(CHECKPOINT_ARRAYS) - set(arrays))
    extra = sorted(set(arrays) - set(CHECKPOINT_ARRAYS))
    try:
        meta = json.loads(bytes(arrays["meta"].astype(np.uint8, copy=False)).decode())
    except Exception:
        raise corrupt(path, "its meta record is not JSON") from None
    if not isinstance(meta, dict) or meta.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(f"'{path}' is not a granchain checkpoint")
    if meta.get("format_version") != CHECKPOINT_VERSION:
        raise ConfigError(f"checkpoint '{path}' has format version "
                          f"{shown(meta.get('format_version'))}; this granchain reads "
                          f"{CHECKPOINT_VERSION}")
    if missing or extra:
        raise corrupt(path, _key_mismatch(missing, extra))
    for name, dtype in CHECKPOINT_ARRAYS.items():
        if arrays[name].dtype != dtype:
            raise corrupt(path, f"{name} has dtype {arrays[name].dtype}, expected "
                           f"{np.dtype(dtype)}")
    if arrays["meta"].ndim != 1 or arrays["sha256"].shape != (64,):
        raise corrupt(path, "its meta record or digest is not a byte string")
    stored = bytes(arrays["sha256"]).decode(errors="replace")
    if stored != checkpoint_digest(arrays):
        raise corrupt(path, "its SHA-256 does not match its contents (damaged)")
    missing = sorted(set(CHECKPOINT_META) - set(meta))
    extra = sorted(set(meta) - set(CHECKPOINT_META))
    if missing or extra:
        raise corrupt(path, "meta record " + _key_mismatch(missing, extra))
    for key, kind in CHECKPOINT_META.items():
        value = meta[key]
        ok = isinstance(value, kind) and not isinstance(value, bool)
        if kind is float:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) \
                and math.isfinite(value) and value >= 0
        if not ok:
            raise corrupt(path, f"meta field {key} = {shown(value)} is not of its type")
    return meta, arrays


def _key_mismatch(missing, extra) -> str:
    return ", ".join(([f"missing {', '.join(missing)}"] if missing else [])
                     + ([f"unexpected {', '.join(shown(e) for e in extra)}"] if extra else []))


def config_of(path, meta) -> tuple[Chain, Run]:
    """The configuration a checked checkpoint's meta record holds; one that is not a
    valid configuration is refused as corrupt.

    Args:
        path: the checkpoint, for the message.
        meta: its meta record.

    Returns:
        The (chain, run) configuration.
    """
    config = meta["config"]
    if set(config) != {"chain", "run"} or not all(isinstance(v, dict) for v in config.values()):
        raise corrupt(path, "its configuration is not {chain, run}")
    try:
        cfg = config_from_dict(config)
    except ConfigError as err:
        raise corrupt(path, f"its configuration is invalid: {err}") from None
    return cfg.chain, cfg.run


def check_state(path, meta, arrays, sim) -> None:
    """Check every array's shape, every count's range, and their agreement with the run;
    a ConfigError (the checkpoint is corrupt) at the first that fails.

    Args:
        path: the checkpoint, for the message.
        meta: its meta record.
        arrays: its arrays.
        sim: the :class:`granchain.integrate.Simulation` it is to resume.
    """
    run, n = sim.run, sim.chain.n

    def need(condition, why):
        if not condition:
            raise corrupt(path, why)

    need(len(meta["run_id"]) == 32 and all(c in "0123456789abcdef" for c in meta["run_id"]),
         "run_id is not 32 hexadecimal digits")
    step, n_samples, active = meta["step"], meta["n_samples"], meta["active"]
    need(0 <= step <= sim.clock.n_steps, f"step {step} outside [0, {sim.clock.n_steps}]")
    need(n_samples == step // sim.stride + 1,
         f"n_samples {n_samples} disagrees with step {step} (expected "
         f"{step // sim.stride + 1})")
    need(sim.lo <= active <= n, f"active {active} outside [{sim.lo}, {n}]")
    need(0 <= meta["bead_steps"] <= n * max(step, 1), "bead_steps out of range")
    need(meta["out"] is None or (meta["out"] and "\0" not in meta["out"]),
         "out is not a path")
    shapes = {"y": (sim.spec.kernel.STATE_ROWS, n),
              "work": (sim.spec.kernel.WORK_ROWS, n),
              "obs": (5,), "samples": (n_samples, N_FIELDS)}
    snap_steps = sorted(s for s in set(sim.clock.steps_at(run.snapshot_times)) if s <= step)
    shapes.update(snap_t=(len(snap_steps),), snap_u=(len(snap_steps), n),
                  snap_v=(len(snap_steps), n))
    n_maps = step // sim.clock.step_at(run.contacts_every) if run.record_contacts else 0
    shapes.update(contact_t=(n_maps,), contacts=(n_maps, sim.n_contacts))
    initial = (n,) if arrays["u_initial"].size else (0,)
    shapes.update(u_initial=initial, v_initial=initial,
                  probe_values=(n_samples, steppers.PROBE_COLUMNS + len(run.sensed_contacts)),
                  maxima=(2, n if run.record_maxima else 0), totals=(steppers.TOTALS,),
                  per_contact=(steppers.PER_CONTACT_ROWS,
                               n + 1 if sim.records_per_contact() else 0))
    shapes["event_log"] = (0, 4)
    if sim.spec.logs_switches and arrays["work"].shape == shapes["work"]:
        try:
            count = sim.spec.switch_count(arrays["work"])
        except ValueError as err:
            raise corrupt(path, str(err)) from None
        shapes["event_log"] = (min(count, run.event_log), 4)
    for name, shape in shapes.items():
        need(arrays[name].shape == shape,
             f"{name} has shape {arrays[name].shape}, expected {shape}")
    # (samples may hold NaN: a front centroid with no front; their times are checked below)
    for name in ("y", "work", "obs", "snap_t", "snap_u", "snap_v", "contact_t", "u_initial",
                 "v_initial", "probe_values", "maxima", "totals", "event_log",
                 "per_contact"):
        need(np.isfinite(arrays[name]).all(), f"{name} holds non-finite values")
    need(np.array_equal(arrays["snap_t"], np.array(snap_steps, dtype=np.float64) * run.dt),
         "snapshot times disagree with the configuration")
    need(((arrays["contacts"] == 0) | (arrays["contacts"] == 1)).all(),
         "the contact map holds values other than 0 and 1")
    expected = np.array([run.front_threshold, run.leading_threshold, run.max_energy_error])
    need(np.array_equal(arrays["obs"][1:4], expected),
         "observation thresholds disagree with the configuration")
    samples = arrays["samples"]
    need(np.array_equal(samples[:, 0], np.arange(n_samples) * sim.stride * run.dt),
         "sample times disagree with the configuration")
    for col, name in enumerate(FIELDS):
        if name in ("front_index", "front_width", "leading_index"):  # stored as integers
            column = samples[:, col]
            need(np.isfinite(column).all() and (column == np.round(column)).all()
                 and (column >= -1).all() and (column <= n).all(),
                 f"samples of {name} are not bead counts in [-1, {n}]")
        elif name != "front_centroid":  # NaN there while no front exists
            need(np.isfinite(samples[:, col]).all(), f"samples of {name} are not finite")


def checkpoint_run_id(path) -> str | None:
    """The run a checkpoint file belongs to.

    Args:
        path: the file.

    Returns:
        Its run id (32 hexadecimal digits), or None if it is not a readable granchain
        checkpoint.
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(bytes(z["meta"]).decode())
        run_id = meta.get("run_id")
        return run_id if isinstance(run_id, str) else None
    except Exception:
        return None


def state_of(sim) -> dict[str, np.ndarray]:
    """Everything a run needs to go on, as named arrays.

    Args:
        sim: the :class:`~granchain.integrate.Simulation`.

    Returns:
        The meta record (JSON), the state and scratch rows, what was recorded so far, a
        user's initial state and the switch log; their SHA-256 is the array ``sha256``.
    """
    meta = {"format": CHECKPOINT_FORMAT, "format_version": CHECKPOINT_VERSION,
            "granchain_version": __version__, "kernel_digest": KERNEL_DIGEST,
            "run_id": sim.run_id,
            "config": Config(chain=sim.chain, run=sim.run).as_dict(),
            "step": sim.step_no, "active": sim.active, "n_samples": sim.n_samples,
            "window_threshold": sim.window_threshold,
            "bead_steps": int(sim.bead_steps), "run_s": sim.run_s,
            "compile_s": sim.compile_s, "out": getattr(sim, "out", None),
            "beads_sha256": beads_digest(sim.model.beads)}
    log = sim.event_log()
    arrays = {
        "meta": np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
        "y": sim.y, "work": sim.work, "obs": sim.obs,
        "samples": sim.samples[:sim.n_samples],
        **dict(zip(("snap_t", "snap_u", "snap_v"), sim.snapshots.arrays(), strict=True)),
        "contact_t": np.array(sim.contact_t, dtype=np.float64),
        "contacts": np.array(sim.contacts, dtype=np.int8).reshape(-1, sim.n_contacts),
        # a user's initial state (empty for the displaced wall): part of the model
        "u_initial": np.empty(0) if sim.initial is None else sim.initial[0],
        "v_initial": np.empty(0) if sim.initial is None else sim.initial[1],
        "probe_values": sim.probes.values[:sim.n_samples],
        "maxima": sim.probes.maxima,
        "totals": sim.probes.totals,
        "per_contact": sim.probes.per_contact,
        "event_log": np.zeros((0, 4)) if log is None else log,
    }
    arrays["sha256"] = np.frombuffer(checkpoint_digest(arrays).encode(), dtype=np.uint8)
    return arrays


def write(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write a checkpoint atomically (a reader never sees half of it).

    Args:
        path: the file.
        arrays: the named arrays, from :func:`state_of`.
    """
    def into(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    atomic_write(path, into)


def restore(sim, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    """Put a checked checkpoint's state and records into a simulation.

    Args:
        sim: the :class:`granchain.integrate.Simulation` of the checkpoint's chain and
            run, set up as for a fresh start.
        meta: the checkpoint's meta record, checked (:func:`check_state`).
        arrays: its arrays, checked.
    """
    sim.y = np.ascontiguousarray(arrays["y"])
    sim.work = np.ascontiguousarray(arrays["work"])
    sim.obs = arrays["obs"].copy()
    sim.samples = np.zeros((sim.clock.records(sim.run.sample_every), N_FIELDS))
    sim.samples[:meta["n_samples"]] = arrays["samples"]
    values = np.zeros((sim.samples.shape[0], steppers.PROBE_COLUMNS + sim.sensors.size))
    values[:meta["n_samples"]] = arrays["probe_values"]
    sim.probes = steppers.Probes(sim.sensors, values,
                                 np.ascontiguousarray(arrays["maxima"]),
                                 arrays["totals"].copy(),
                                 np.ascontiguousarray(arrays["per_contact"]))
    sim.step_no, sim.active = meta["step"], meta["active"]
    sim.window_threshold = float(meta["window_threshold"])
    sim.n_samples, sim.bead_steps = meta["n_samples"], meta["bead_steps"]
    sim.run_s, sim.compile_s = float(meta["run_s"]), float(meta["compile_s"])
    sim.state, sim.message = "interrupted", "resumed"
    sim.snapshots.restore(arrays["snap_t"], arrays["snap_u"], arrays["snap_v"])
    sim.contact_t = list(arrays["contact_t"])
    sim.contacts = list(arrays["contacts"])
    sim.out = meta["out"]
    sim.run_id = meta["run_id"]
