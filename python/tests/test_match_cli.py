"""Matcher.match gives what `oanet match --json` writes for the same pair, options and model (the
default model, resolved as the command resolves it), from paths or from pixel arrays."""
import numpy as np
import pytest

import oanet_vk
from conftest import read_json, run_cli, shared_pair


def expect_same_as_cli(result, report, matcher):
    assert report["checkpoint"] == result.checkpoint
    assert report["device"] == matcher.device
    np.testing.assert_array_equal(result.keypoints0, np.float32(report["keypoints0"]))
    np.testing.assert_array_equal(result.keypoints1, np.float32(report["keypoints1"]))
    matches = report["matches"]
    assert len(result.logits) == len(matches) > 8
    np.testing.assert_array_equal(result.matches, [[m["index0"], m["index1"]] for m in matches])
    np.testing.assert_array_equal(result.logits, np.float32([m["logit"] for m in matches]))
    np.testing.assert_array_equal(result.weights, np.float32([m["weight"] for m in matches]))
    np.testing.assert_array_equal(result.inlier, [m["inlier"] for m in matches])
    if "ransac_inlier" in matches[0]:
        np.testing.assert_array_equal(result.ransac_inlier, [m["ransac_inlier"] for m in matches])
    else:
        assert result.ransac_inlier is None
    assert result.inliers == report["inliers"] == int(result.inlier.sum())
    np.testing.assert_array_equal(result.F.ravel(), report["F"])
    assert result.calibrated == report["calibrated"]
    if result.calibrated:
        np.testing.assert_array_equal(result.E.ravel(), report["E"])
        assert result.pose_ok == report["pose"]["ok"]
        assert result.pose_failure == report["pose"].get("reason", "")
    if result.pose_ok:
        np.testing.assert_array_equal(result.R.ravel(), report["pose"]["R"])
        np.testing.assert_array_equal(result.t, report["pose"]["t"])
    assert set(result.timings) == set(report["timings_ms"])


@pytest.mark.parametrize("ransac", [False, True])
def test_match_equals_oanet_match_json(pair, tmp_path, ransac):
    K = ",".join(map(str, pair.K))
    flags = ["--ransac"] if ransac else []
    run_cli("match", pair.path0, pair.path1, "--K0", K, "--device", "cpu", "--features", 500,
            "--json", tmp_path / "r.json", *flags)
    matcher = oanet_vk.Matcher(device="cpu", features=500, ransac=ransac)
    result = matcher.match(pair.path0, str(pair.path1), K0=pair.K, K1=pair.K)
    expect_same_as_cli(result, read_json(tmp_path / "r.json"), matcher)
    assert result.timings["network"] > 0 and result.timings["features"] > 0


def test_pixel_arrays_match_as_their_files(pair):
    matcher = oanet_vk.Matcher(device="cpu", features=500)
    files = matcher.match(pair.path0, pair.path1, pair.K, pair.K)
    arrays = matcher.match(pair.bgr(0), pair.bgr(1), pair.K, pair.K)
    np.testing.assert_array_equal(arrays.keypoints0, files.keypoints0)
    np.testing.assert_array_equal(arrays.matches, files.matches)
    np.testing.assert_array_equal(arrays.logits, files.logits)
    np.testing.assert_array_equal(arrays.E, files.E)
    grey = matcher.match(pair.bgr(0)[:, :, 1].copy(), pair.bgr(1)[:, :, 1].copy(), pair.K, pair.K)
    assert len(grey.logits) > 8 and grey.calibrated and grey.E.shape == grey.F.shape == (3, 3)
    d = arrays.to_dict()
    assert set(d) >= {"keypoints0", "matches", "logits", "inlier", "E", "F", "R", "t", "timings"}
    np.testing.assert_array_equal(d["logits"], arrays.logits)


def test_match_on_a_shared_pair_equals_oanet_match_json(tmp_path):
    image0, image1, K0, K1 = shared_pair()
    run_cli("match", image0, image1, "--K0", ",".join(map(str, K0)), "--K1",
            ",".join(map(str, K1)), "--device", "cpu", "--max-size", 1024, "--json",
            tmp_path / "r.json")
    matcher = oanet_vk.Matcher(device="cpu", max_size=1024)
    result = matcher.match(image0, image1, np.array([[K0[0], 0, K0[2]], [0, K0[1], K0[3]],
                                                     [0, 0, 1]]), K1)
    expect_same_as_cli(result, read_json(tmp_path / "r.json"), matcher)
    assert result.pose_ok and result.inliers > 50


def test_match_without_k_takes_it_as_oanet_match_does(pair, tmp_path):
    # Neither is given a checkpoint: both run a pair without K on the fundamental-mode model shipped
    # beside the default (docs/matching.md, "The model"), F alone.
    run_cli("match", pair.path0, pair.path1, "--device", "cpu", "--features", 500,
            "--json", tmp_path / "r.json")
    report = read_json(tmp_path / "r.json")
    matcher = oanet_vk.Matcher(device="cpu", features=500)
    result = matcher.match(pair.path0, pair.path1)
    assert [result.k_source0, result.k_source1] == [i["K_source"] for i in report["images"]]
    assert (result.k_source0, result.k_source1) == ("none", "none")
    assert result.checkpoint == report["checkpoint"] != matcher.checkpoint
    assert not result.calibrated and result.E is None
    expect_same_as_cli(result, report, matcher)
    one = matcher.match(pair.path0, pair.path1, K0=pair.K)
    assert (one.k_source0, one.k_source1) == ("none", "none")  # F alone: one K is not used
    assert one.to_dict()["checkpoint"] == result.checkpoint
    both = matcher.match(pair.path0, pair.path1, K0=pair.K, K1=pair.K)
    assert both.checkpoint == matcher.checkpoint and both.calibrated
