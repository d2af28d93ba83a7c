"""Matcher.filter on a parity fixture's inputs gives, bit for bit, the logits of the eval forward
`oanet check-parity` runs (the CPU reference in float; the Vulkan network in exact mode), so
within check-parity's tolerance of the published model's. The fixture's xs are normalized
coordinates: with K = (1, 1, 0, 0) the pixels are those coordinates."""
import json
import subprocess

import numpy as np
import pytest

import oanet_vk
from conftest import SHARED, TINY_FIXTURE, read_json, run_cli, tool

IDENTITY_K = (1.0, 1.0, 0.0, 0.0)
FIXTURES = [TINY_FIXTURE] + sorted((SHARED / "fixtures" / "oanet-parity").glob("*.h5"))


def parity_case(fixture, device, folder):
    """parity_case's checkpoint of the fixture's model and its case (xs, logits)."""
    checkpoint, case = folder / "model.h5", folder / "case.json"
    done = subprocess.run([tool("OANET_PARITY_CASE"), fixture, checkpoint, case, device],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    c = read_json(case)
    shape = (c["batch"], c["points"])
    return (checkpoint, np.float32(c["xs"]).reshape(shape + (4,)),
            np.float32(c["logits"]).reshape(shape), np.float64(c["published_logits"]).reshape(shape))


def check_parity_group(fixture, device, group):
    report = json.loads(run_cli("check-parity", fixture, "--device", device, "--json"))
    return next(g for g in report["groups"] if g["name"] == group)


def filter_equals_check_parity(fixture, device, tmp_path):
    checkpoint, xs, logits, published = parity_case(fixture, device, tmp_path)
    precision = "exact" if device == "vulkan" else "float"  # the CPU reference, not cpu's default
    matcher = oanet_vk.Matcher(checkpoint, device=device, precision=precision)
    batch = matcher.filter_batch(list(xs), K0=[IDENTITY_K] * len(xs), K1=[IDENTITY_K] * len(xs))
    ours = np.stack([r.logits for r in batch])
    np.testing.assert_array_equal(ours, logits)
    for b, r in enumerate(batch):  # one pair at a time: the same
        np.testing.assert_array_equal(matcher.filter(xs[b], IDENTITY_K, IDENTITY_K).logits, ours[b])
    # check-parity's eval/logits group is the largest error over the stages; ours is the last's.
    group = check_parity_group(fixture, device, "eval/logits")
    error = np.abs(ours - published).max() / np.abs(published).max()
    assert group["passed"] and error <= group["tolerance"]
    assert error <= group["error"] * (1 + 1e-6)


@pytest.mark.parametrize("fixture", FIXTURES, ids=lambda f: f"{f.parent.name}/{f.stem}")
def test_filter_equals_the_cpu_reference_and_check_parity(fixture, tmp_path):
    filter_equals_check_parity(fixture, "cpu", tmp_path)


@pytest.mark.vulkan
@pytest.mark.parametrize("fixture", FIXTURES, ids=lambda f: f"{f.parent.name}/{f.stem}")
def test_filter_equals_the_vulkan_network_and_check_parity(fixture, tmp_path, vulkan):
    filter_equals_check_parity(fixture, "vulkan", tmp_path)
