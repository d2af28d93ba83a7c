"""Shared helpers of the oanet_vk tests (run by ctest: python/CMakeLists.txt sets the environment).

Images are made here (a random texture and a second view of it, written as PPM, which OpenCV
reads), so the tests need no files; /work/shared adds a real pair where present.
"""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import oanet_vk

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
TINY_FIXTURE = REPO / "tests" / "fixtures" / "tiny_C32_K16_seed2_B2_N200.h5"


def pytest_configure(config):
    config.addinivalue_line("markers", "vulkan: needs a Vulkan device (ctest label vulkan)")


def tool(name):
    """The build's executable that ctest names in the environment variable |name|."""
    path = os.environ.get(name)
    if not path:
        pytest.skip(f"{name} is not set (run the tests through ctest)")
    return path


def run_cli(*arguments):
    """`oanet ARGUMENTS...`: its stdout; a non-zero exit fails the test with what it said."""
    done = subprocess.run([tool("OANET_CLI"), *map(str, arguments)], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


@pytest.fixture(autouse=True)
def no_validation_messages(request, capfd):
    """A vulkan test fails on any message of VK_LAYER_KHRONOS_validation (OANET_VALIDATION=1)."""
    yield
    if request.node.get_closest_marker("vulkan"):
        err = capfd.readouterr().err
        assert "vulkan validation:" not in err, err


@pytest.fixture
def vulkan():
    """Skips a test where no Vulkan device is usable."""
    try:
        return oanet_vk.devices()
    except oanet_vk.DeviceError as e:
        pytest.skip(str(e))


def texture(height, width, seed):
    """Blurred noise with rectangles: corners and blobs at several scales for SIFT. H×W×3 uint8."""
    rng = np.random.default_rng(seed)
    noise = rng.uniform(0, 255, (height + 4, width + 4))
    blurred = sum(noise[i:i + height, j:j + width] for i in range(5) for j in range(5)) / 25
    image = np.repeat(blurred[:, :, None], 3, axis=2)
    for _ in range(height * width // 300):
        y, x = rng.integers(0, height), rng.integers(0, width)
        h, w = rng.integers(3, 20, size=2)
        image[y:y + h, x:x + w] = rng.uniform(0, 255, 3)
    return image.astype(np.uint8)


def write_ppm(path, rgb):
    """|rgb| (H×W×3 uint8) as a binary PPM; OpenCV reads it back as BGR."""
    height, width, _ = rgb.shape
    Path(path).write_bytes(b"P6\n%d %d\n255\n" % (width, height) + rgb.tobytes())


class ImagePair:
    """Two views of one texture: image 1 is image 0 shifted by (9, 5) pixels, a little darker."""

    def __init__(self, folder, height=180, width=240):
        big = texture(height + 20, width + 20, seed=7)
        self.rgb0 = np.ascontiguousarray(big[:height, :width])
        self.rgb1 = np.ascontiguousarray((big[5:height + 5, 9:width + 9] * 0.9).astype(np.uint8))
        self.path0, self.path1 = Path(folder) / "a.ppm", Path(folder) / "b.ppm"
        write_ppm(self.path0, self.rgb0)
        write_ppm(self.path1, self.rgb1)
        self.K = (200.0, 200.0, width / 2, height / 2)  # fx, fy, cx, cy

    def bgr(self, index):
        return np.ascontiguousarray((self.rgb0, self.rgb1)[index][:, :, ::-1])


@pytest.fixture
def pair(tmp_path):
    return ImagePair(tmp_path)


def shared_pair():
    """The first pair of a training scene of /work/shared/data: its two image paths and K0, K1
    as (fx, fy, cx, cy); skips without it."""
    scene = SHARED / "data" / "strecha_castle_p19"
    pairs = scene / "pairs_with_gt.txt"
    if not pairs.is_file():
        pytest.skip(f"{pairs} is not there")
    tokens = pairs.read_text().split("\n")[0].split()
    K0 = [float(v) for v in tokens[4:13]]
    K1 = [float(v) for v in tokens[13:22]]
    return (scene / "images" / tokens[0], scene / "images" / tokens[1],
            (K0[0], K0[4], K0[2], K0[5]), (K1[0], K1[4], K1[2], K1[5]))


def rows_of(result):
    """A MatchResult's matches as filter's N×4 correspondences."""
    return np.ascontiguousarray(np.hstack([result.keypoints0[result.matches[:, 0]],
                                           result.keypoints1[result.matches[:, 1]]]))


def read_json(path):
    return json.loads(Path(path).read_text())
