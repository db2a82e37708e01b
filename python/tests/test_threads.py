"""Classification from several threads at once gives the single-thread results; the GIL is
released while the library works."""

import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import ironbag
from conftest import CONFIG


@pytest.fixture(scope="module")
def clouds(scans):
    return [ironbag.read_cloud(p) for p in scans]


def test_python_threads_give_the_single_thread_results(data, clouds):
    model = ironbag.Model.load(data["model"])  # fresh: every thread makes its classifier at once
    expected = [ironbag.Model.load(data["model"]).classify(c).to_dict() for c in clouds]
    threads = 4
    start = threading.Barrier(threads)
    orders = [np.random.default_rng(seed).permutation(len(clouds)) for seed in range(threads)]

    def work(order):
        start.wait()
        return [(i, model.classify(clouds[i]).to_dict()) for i in order]

    with ThreadPoolExecutor(threads) as pool:
        for results in pool.map(work, orders):
            assert len(results) == len(clouds)
            for i, got in results:
                assert got == expected[i]


def test_classify_many_gives_the_loops_results_whatever_the_threads(model, clouds):
    expected = [model.classify(c).to_dict() for c in clouds]
    for threads in (1, 2, 0):
        assert [r.to_dict() for r in model.classify_many(clouds, threads=threads)] == expected
    assert [r.to_dict() for r in model.classify_many(iter(clouds), threads=2)] == expected
    with ThreadPoolExecutor(3) as pool:
        for results in pool.map(lambda _: model.classify_many(clouds, threads=2), range(3)):
            assert [r.to_dict() for r in results] == expected
    assert model.classify_many([]) == []


def test_training_does_not_depend_on_the_thread_count(data, model):
    for threads in (1, 2):
        trained = ironbag.train_folder(data["shapes"], config=CONFIG, threads=threads)
        np.testing.assert_array_equal(trained.signatures, model.signatures)


def runs_without_the_gil(work):
    """Whether the main thread gets to run while another thread is inside `work()`.

    With a switch interval of an hour the interpreter never takes the GIL away from a thread, so
    the main thread can run during the call only if the call releases the GIL (this asserts an
    order of events, not a duration).
    """
    entered, done = threading.Event(), threading.Event()

    def worker():
        entered.set()
        work()
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(3600.0)
    try:
        thread = threading.Thread(target=worker)
        thread.start()
        entered.wait()
        during = not done.is_set()
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    return during


def test_the_gil_is_released_while_classifying_and_training(model, clouds, data):
    # One large cloud (copies of the scans side by side, 3 m apart) takes long enough to classify.
    big = np.vstack([c + np.float32([3.0 * i, 0.0, 0.0]) for i, c in enumerate(clouds * 4)])
    assert runs_without_the_gil(lambda: model.classify(big))
    assert runs_without_the_gil(lambda: model.classify_many(clouds * 4, threads=1))
    assert runs_without_the_gil(lambda: ironbag.train_folder(data["shapes"], config=CONFIG, threads=1))
    # The check itself: a call that holds the GIL is caught.
    assert not runs_without_the_gil(lambda: sum(range(3_000_000)))
