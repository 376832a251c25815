"""The process pool of ``reproduce`` and ``validate``: an interrupt ends its tasks."""

import time

import pytest

from granchain._pool import process_pool


def test_an_interrupted_pool_ends_its_running_and_queued_tasks_at_once():
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt), process_pool(2) as pool:
        futures = [pool.submit(time.sleep, 60) for _ in range(4)]
        time.sleep(0.5)  # two running, two queued
        raise KeyboardInterrupt
    assert time.perf_counter() - t0 < 15  # the executor's own exit would take 120 s
    assert all(f.cancelled() or f.done() for f in futures)


def test_a_pool_left_normally_returns_every_result():
    with process_pool(2) as pool:
        assert list(pool.map(abs, [-1, -2, 3])) == [1, 2, 3]
