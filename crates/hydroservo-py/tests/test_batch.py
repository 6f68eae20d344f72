"""Contract: the batch functions equal their one-item functions item by item, on any
number of threads, in the broadcast shape; and they release the GIL while they run."""

import threading
import time

import numpy as np
import pytest

import hydroservo as hs


def test_critical_many_equals_critical_item_by_item():
    vs = np.array([0.016, 0.02, 0.03, 0.045])
    hs_ = np.array([[10e-6], [20e-6]])
    table = hs.critical_many(vs, hs_)
    assert table.x0_critical.shape == (2, 4)
    for i in range(2):
        for j in range(4):
            one = hs.critical(hs.Plant.from_air(vs[j]), hs_[i, 0])
            assert table.x0_critical[i, j] == one.x0_critical
            assert table.amplitude_critical[i, j] == one.amplitude_critical
            assert table.period[i, j] == one.period
            assert table.reason[i, j] == one.reason


def test_a_batch_is_the_same_on_any_number_of_threads():
    vs = np.geomspace(0.0152, 0.05, 24)
    one = hs.critical_many(vs, 20e-6, threads=1)
    for threads in (2, 3, None):
        other = hs.critical_many(vs, 20e-6, threads=threads)
        for key in ("x0_critical", "amplitude_critical", "period"):
            np.testing.assert_array_equal(one[key], other[key])
    k = np.linspace(3100.0, 30000.0, 16)
    a = hs.limit_cycle_many(k, 1e-3, 10e-6, threads=1)
    b = hs.limit_cycle_many(k, 1e-3, 10e-6, threads=2)
    np.testing.assert_array_equal(a.amplitude, b.amplitude)
    assert a.amplitude[3] == hs.limit_cycle(hs.Plant(k[3], 1e-3), 10e-6).amplitude


def test_items_without_an_orbit_are_nan_with_their_reason():
    # Below K·T = 3.0448 the second-order loop's release dies out: no limit cycle.
    t = hs.limit_cycle_many([1000.0, 5000.0], 1e-3, 1e-5)
    assert np.isnan(t.amplitude[0]) and not np.isnan(t.amplitude[1])
    assert t.reason[0] == hs.limit_cycle(hs.Plant(1000.0, 1e-3), 1e-5).reason


def test_a_batch_releases_the_gil():
    vs = np.geomspace(0.0152, 0.05, 256)
    done = threading.Event()
    span = []

    def work():
        start = time.perf_counter()
        hs.critical_many(vs, 20e-6, threads=1)
        span.append(time.perf_counter() - start)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    ticks = [time.perf_counter()]
    while not done.is_set():
        ticks.append(time.perf_counter())
    worker.join()
    gap = float(np.max(np.diff(ticks))) if len(ticks) > 1 else span[0]
    # Had the batch held the GIL, this thread would have stopped for the whole batch:
    # one gap as long as the batch. Released, it goes on with only the scheduler's gaps.
    assert gap < 0.5 * span[0], (gap, span[0])


def test_bad_batches_are_refused():
    with pytest.raises(ValueError, match="at v = 2"):
        hs.critical_many([0.02, 2.0], 20e-6)
    with pytest.raises(ValueError, match="threads = 0"):
        hs.critical_many([0.02], 20e-6, threads=0)
    with pytest.raises(ValueError, match="broadcast"):
        hs.critical_many(np.zeros(3), np.zeros(2))
    with pytest.raises(ValueError, match="h = -1"):
        hs.limit_cycle_many([4000.0], [1e-3], [-1.0])
