import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

#: the test files that take longest (1 to 4 minutes each on 2 cores, longest first; the
#: dissipation tests compile most), started first: pytest-xdist hands out whole files
#: (--dist loadfile) in collection order (--no-loadscope-reorder), so that no long file
#: starts when the other process is nearly done and the suite ends on one core
LONGEST_FIRST = ("test_kernels.py", "test_readme.py", "test_reproduce.py",
                 "test_files_and_inputs.py", "test_sweep.py", "test_sweep_store.py",
                 "test_dissipation.py", "test_docs.py", "test_reliability.py",
                 "test_events.py", "test_validate.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: files keep
    # their own order, the rest keep theirs


@pytest.fixture(autouse=True)
def _strict_numpy():
    # underflow is expected (exponentially small precursors); everything else is a bug
    with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
        yield


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


@pytest.fixture
def interrupt_and_resume(tmp_path):
    """A function (chain, run, fraction) -> the Simulation resumed from the checkpoint
    that a Ctrl-C (KeyboardInterrupt at the first record past fraction x n_steps, from
    a snapshot or a contact map) made the run write."""
    from granchain.integrate import Simulation

    def interrupted(chain, run, fraction):
        sim = Simulation(chain, run)
        original = sim._record

        def record_then_interrupt(step):
            original(step)
            if step > fraction * run.n_steps:
                raise KeyboardInterrupt

        sim._record = record_then_interrupt
        assert sim.advance(checkpoint=tmp_path / "c.ckpt") == "interrupted"
        return Simulation.from_checkpoint(tmp_path / "c.ckpt")

    return interrupted
