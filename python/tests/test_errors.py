"""Bad input is a ValueError naming the argument (numpy checks in the binding, the library's own
checks with its message); a device fault is oanet_vk.DeviceError, a RuntimeError."""
import os
import subprocess
import sys

import numpy as np
import pytest

import oanet_vk


@pytest.fixture(scope="module")
def matcher():
    return oanet_vk.Matcher(device="cpu", features=300)


def rows(n=20, dtype=np.float32):
    return np.random.default_rng(1).uniform(0, 200, (n, 4)).astype(dtype)


def side(n=20):
    return np.full((n, 2), 0.5, np.float32)


K = (200.0, 200.0, 100.0, 80.0)

BAD_ROWS = {
    "int32": (rows().astype(np.int32), "float32 or float64"),
    "float16": (rows().astype(np.float16), "float32 or float64"),
    "object": (rows().astype(object), "float32 or float64"),
    "big-endian": (rows().astype(">f4"), "native byte order"),
    "N×3": (rows()[:, :3].copy(), "N×4"),
    "1-D": (rows().ravel(), "N×4"),
    "3-D": (rows().reshape(1, 20, 4), "N×4"),
    "NaN": (np.where(np.eye(20, 4, k=0, dtype=bool), np.nan, rows()).astype(np.float32),
            "is nan"),
    "inf": (np.where(np.eye(20, 4, k=1, dtype=bool), np.inf, rows()).astype(np.float32),
            "finite"),
    "non-contiguous": (rows(40)[::2], "C-contiguous"),
    "Fortran order": (np.asfortranarray(rows()), "C-contiguous"),
    "empty": (np.zeros((0, 4), np.float32), "empty"),
    "a list": (rows().tolist(), "numpy array"),
}


@pytest.mark.parametrize("case", BAD_ROWS)
def test_bad_correspondences_raise_value_error_naming_them(matcher, case):
    array, message = BAD_ROWS[case]
    with pytest.raises(ValueError, match=message) as e:
        matcher.filter(array, K, K, side(len(array) if hasattr(array, "__len__") else 20))
    assert str(e.value).startswith("correspondences")


@pytest.mark.parametrize("case", ["int32", "NaN", "non-contiguous", "empty", "N×3"])
def test_bad_side_channels_raise_value_error_naming_them(matcher, case):
    s = {"int32": side().astype(np.int32), "NaN": np.where(side() > 0, np.nan, 0),
         "non-contiguous": np.full((40, 2), 0.5)[::2], "empty": np.zeros((0, 2)),
         "N×3": np.zeros((20, 3))}[case]
    with pytest.raises(ValueError, match="^side"):
        matcher.filter(rows(), K, K, s)


def test_side_channels_must_fit_the_model(matcher):
    assert matcher.side_channels == ["ratio", "mutual"]
    with pytest.raises(ValueError, match="side: the model takes ratio, mutual"):
        matcher.filter(rows(), K, K)
    with pytest.raises(ValueError, match="side has 19 rows for 20 correspondences"):
        matcher.filter(rows(), K, K, side(19))


def test_library_checks_arrive_as_value_errors_with_their_message(matcher):
    with pytest.raises(ValueError, match="filter: 7 correspondences, at least 8"):
        matcher.filter(rows(7), K, K, side(7))
    with pytest.raises(ValueError, match="K0: field fx is -1"):
        matcher.filter(rows(), (-1, 200, 100, 80), K, side())
    with pytest.raises(ValueError, match="K0, K1: give the intrinsics of both"):
        matcher.filter(rows(), K, None, side())
    with pytest.raises(ValueError, match="essential-mode model"):
        matcher.filter(rows(), None, None, side())
    with pytest.raises(ValueError, match="/nonexistent.png"):
        matcher.match("/nonexistent.png", "/nonexistent.png", K, K)
    # Options are named as MatcherOptions fields, never as the CLI's flags.
    with pytest.raises(ValueError, match="MatcherOptions::precision: double"):
        oanet_vk.Matcher(device="cpu", precision="double")
    with pytest.raises(ValueError, match="MatcherOptions::precision: float is the CPU reference's; "
                       "on Vulkan use exact"):
        oanet_vk.Matcher(device="vulkan", precision="float")
    with pytest.raises(ValueError, match="MatcherOptions::device: must be auto, vulkan or cpu"):
        oanet_vk.Matcher(device="gpu")
    with pytest.raises(ValueError, match="features must be at least 8"):
        oanet_vk.Matcher(device="cpu", features=3)
    with pytest.raises(ValueError, match="max_size must be an int or None"):
        oanet_vk.Matcher(device="cpu", max_size="big")
    with pytest.raises(ValueError, match="PyTorch file"):
        oanet_vk.Matcher("model_best.pth", device="cpu")


@pytest.mark.parametrize("K0, message", [
    ((200, 200, 100), "4 numbers"), ("abc", "4 numbers"),
    ([[200, 0.5, 100], [0, 200, 80], [0, 0, 1]], "no skew"), ((200, np.nan, 100, 80), "finite")])
def test_bad_intrinsics_raise_value_error_naming_them(matcher, K0, message):
    with pytest.raises(ValueError, match=message) as e:
        matcher.filter(rows(), K0, K, side())
    assert str(e.value).startswith("K0")


def test_bad_images_raise_value_error_naming_them(matcher):
    good = np.zeros((60, 80, 3), np.uint8)
    for bad, message in [(good.astype(np.float32), "uint8"), (np.zeros((60, 80, 4), np.uint8),
                         "H×W×3"), (good[:, ::2], "C-contiguous"),
                         (np.zeros((0, 80, 3), np.uint8), "empty"), (None, "numpy array")]:
        with pytest.raises(ValueError, match=message) as e:
            matcher.match(good, bad, K, K)
        assert str(e.value).startswith("image1"), str(e.value)
    with pytest.raises(ValueError, match="two paths or two arrays"):
        matcher.match(good, "a.png", K, K)


def test_batch_errors_name_the_pair(matcher):
    with pytest.raises(ValueError, match=r"^correspondences\[1\] must be N×4"):
        matcher.filter_batch([rows(), rows()[:, :2].copy()], [K, K], [K, K], [side(), side()])
    with pytest.raises(ValueError, match="K1 has 1 entries for 2 pairs"):
        matcher.filter_batch([rows(), rows()], [K, K], [K], [side(), side()])
    with pytest.raises(ValueError, match="filter pair 1: K0: field fx is 0"):
        matcher.filter_batch([rows(), rows()], [K, (0, 1, 1, 1)], [K, K], [side(), side()])
    with pytest.raises(ValueError, match="empty list"):
        matcher.filter_batch([])


@pytest.mark.vulkan
def test_a_device_fault_is_a_runtime_error_with_the_library_message(vulkan):
    # In a child process: the injected fault loses that process's device.
    code = ("import numpy as np, oanet_vk\n"
            "try:\n"
            "    m = oanet_vk.Matcher(device='vulkan')\n"
            "    xy = np.random.default_rng(0).uniform(0, 200, (50, 4)).astype(np.float32)\n"
            "    m.filter(xy, (200, 200, 100, 80), (200, 200, 100, 80), np.full((50, 2), .5))\n"
            "except RuntimeError as e:\n"
            "    print(type(e).__name__, isinstance(e, oanet_vk.DeviceError), e)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, OANET_FAULT="device_lost@1"))
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("DeviceError True "), done.stdout
    assert "OANET_FAULT" in done.stdout, done.stdout


def test_the_benchmark_hook_checks_its_input_and_times_the_cpp_call(matcher):
    seconds = matcher._cpp_filter_seconds(rows(), K, K, side(), repeats=3)
    assert len(seconds) == 3 and all(s > 0 for s in seconds)
    with pytest.raises(ValueError, match="^correspondences"):
        matcher._cpp_filter_seconds(rows().astype(np.int32), K, K, side())
