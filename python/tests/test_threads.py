"""One Matcher used from two threads gives the results it gives from one (its calls run one at a
time), and the GIL is released while the network runs, so other Python threads go on."""
import threading
import time

import numpy as np
import pytest

import oanet_vk
from conftest import rows_of


def inputs_of(pair, matcher, count=4):
    rows = rows_of(matcher.match(pair.path0, pair.path1, pair.K, pair.K))
    rng = np.random.default_rng(5)
    out = []
    for i in range(count):
        xy = np.ascontiguousarray(rows[i:], np.float32)
        side = np.column_stack([rng.uniform(0.3, 1, len(xy)), rng.integers(0, 2, len(xy))])
        out.append((xy, np.ascontiguousarray(side, np.float32)))
    return out


def two_threads_equal_one(pair, device):
    matcher = oanet_vk.Matcher(device=device, features=400)
    inputs = inputs_of(pair, matcher)
    alone = [matcher.filter(xy, pair.K, pair.K, side).logits for xy, side in inputs]
    image = matcher.match(pair.bgr(0), pair.bgr(1), pair.K, pair.K).logits
    results, errors = {}, []

    def work(name):
        try:
            for round in range(3):
                for i, (xy, side) in enumerate(inputs):
                    results[(name, round, i)] = matcher.filter(xy, pair.K, pair.K, side).logits
                results[(name, round, "match")] = matcher.match(pair.bgr(0), pair.bgr(1),
                                                                pair.K, pair.K).logits
        except Exception as e:  # reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(name,)) for name in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(results) == 2 * 3 * (len(inputs) + 1)
    for (name, round, i), logits in results.items():
        np.testing.assert_array_equal(logits, image if i == "match" else alone[i])


def test_two_threads_give_the_results_of_one_on_the_cpu(pair):
    two_threads_equal_one(pair, "cpu")


@pytest.mark.vulkan
def test_two_threads_give_the_results_of_one_on_vulkan(pair, vulkan):
    two_threads_equal_one(pair, "vulkan")


def test_two_matchers_run_at_once(pair):
    matchers = [oanet_vk.Matcher(device="cpu", features=400) for _ in range(2)]
    inputs = inputs_of(pair, matchers[0], count=2)
    alone = [matchers[0].filter(xy, pair.K, pair.K, side).logits for xy, side in inputs]
    results, errors = {}, []

    def work(m):
        try:
            for round in range(3):
                for i, (xy, side) in enumerate(inputs):
                    results[(m, round, i)] = matchers[m].filter(xy, pair.K, pair.K, side).logits
        except Exception as e:  # reported by the main thread
            errors.append(e)

    threads = [threading.Thread(target=work, args=(m,)) for m in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(results) == 2 * 3 * len(inputs)
    for (_, _, i), logits in results.items():
        np.testing.assert_array_equal(logits, alone[i])


def test_the_gil_is_released_while_the_library_runs():
    matcher = oanet_vk.Matcher(device="cpu")
    rng = np.random.default_rng(2)
    xy = [rng.uniform(0, 640, (2000, 4)).astype(np.float32) for _ in range(2)]
    side = [np.full((2000, 2), 0.5, np.float32)] * 2
    K = [(500.0, 500.0, 320.0, 240.0)] * 2
    network, done = [], threading.Event()

    def call():
        for _ in range(2):
            network.append(matcher.filter_batch(xy, K, K, side)[0].timings["network"] / 1e3)
        done.set()

    worker = threading.Thread(target=call)
    worker.start()
    longest, last = 0.0, time.perf_counter()
    while not done.is_set():  # runs whenever this thread holds the GIL
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    # Holding the GIL through a call would stop this loop for the whole call.
    assert longest < 0.5 * min(network), (longest, network)
