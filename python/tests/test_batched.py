"""Matcher.filter_batch: the pairs of one N run as one batch (one forward), and every result is
that of Matcher.filter on the pair alone, in the order given."""
import numpy as np
import pytest

import oanet_vk
from conftest import rows_of


def pairs_of(pair, matcher):
    """Four pairs from the matches of |pair|: three of one N (one uncalibrated), one shorter."""
    rows = rows_of(matcher.match(pair.path0, pair.path1, pair.K, pair.K))
    n = len(rows) - 10
    assert n >= 30
    rng = np.random.default_rng(3)
    side = np.ascontiguousarray(np.column_stack([rng.uniform(0.3, 1.0, len(rows)),
                                                 rng.integers(0, 2, len(rows))]), np.float32)
    cuts = [slice(0, n), slice(10, n + 10), slice(5, n + 5), slice(0, n // 2)]
    xy = [np.ascontiguousarray(rows[c]) for c in cuts]
    sides = [np.ascontiguousarray(side[c]) for c in cuts]
    K = [pair.K, pair.K, pair.K, pair.K]
    return xy, K, sides


def expect_equal(a, b):
    for name, value in a.to_dict().items():
        if name == "timings":
            continue
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(value, getattr(b, name), err_msg=name)
        else:
            assert value == getattr(b, name), name


def batched_equals_per_pair(pair, device, ransac):
    matcher = oanet_vk.Matcher(device=device, features=400, ransac=ransac)
    assert matcher.side_channels == ["ratio", "mutual"]
    xy, K, side = pairs_of(pair, matcher)
    batch = matcher.filter_batch(xy, K0=K, K1=K, side=side)
    assert len(batch) == len(xy)
    for i, result in enumerate(batch):
        assert len(result.logits) == len(xy[i])
        expect_equal(result, matcher.filter(xy[i], K[i], K[i], side[i]))
    # the batch kept its pairs apart: pairs 0 and 2 share most rows, yet score differently
    assert not np.array_equal(batch[0].logits, batch[2].logits)
    assert batch[0].timings["network"] == batch[1].timings["network"]  # one forward


@pytest.mark.parametrize("ransac", [False, True])
def test_batched_equals_per_pair_on_the_cpu(pair, ransac):
    batched_equals_per_pair(pair, "cpu", ransac)


@pytest.mark.vulkan
def test_batched_equals_per_pair_on_vulkan(pair, vulkan):
    batched_equals_per_pair(pair, "vulkan", False)
