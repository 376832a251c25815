"""A process pool that an interrupt stops at once."""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

from .errors import ConfigError


def check_workers(workers) -> None:
    """Refuse a process count below 1, in one line.

    Args:
        workers: the processes asked for (``--workers``).

    Raises:
        ConfigError: naming the parameter and its allowed range.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"invalid --workers = {workers!r}; allowed: an integer >= 1")


@contextmanager
def process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A :class:`~concurrent.futures.ProcessPoolExecutor` whose tasks, queued and
    running, end when the block is left by an exception (a Ctrl-C): the executor's own
    exit would wait for every queued task to run first.

    Args:
        workers: the processes.
    """
    pool = ProcessPoolExecutor(max_workers=workers)
    try:
        yield pool
    except BaseException:
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in processes:
            proc.terminate()
        for proc in processes:
            proc.join(timeout=10)
        raise
    pool.shutdown(wait=True)
