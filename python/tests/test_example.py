"""examples/python/sift_filter.py (OpenCV SIFT matches through Matcher.filter, then RANSAC, next
to the ratio test) runs on a pair and prints its three poses; skipped without OpenCV's module."""
import os
import subprocess
import sys

import pytest

from conftest import REPO


def test_the_sift_example_runs(pair):
    pytest.importorskip("cv2")
    done = subprocess.run([sys.executable, REPO / "examples" / "python" / "sift_filter.py",
                           pair.path0, pair.path1, ",".join(map(str, pair.K))],
                          capture_output=True, text=True, env=os.environ)
    assert done.returncode == 0, done.stdout + done.stderr
    lines = done.stdout.splitlines()
    assert "SIFT matches, OANet on" in lines[0], done.stdout
    for line, name in zip(lines[1:3], ["ratio test", "OANet (logit > 0), then RANSAC"]):
        assert line.startswith(name) and "rotation" in line, done.stdout
    # The pair is a pure image shift, which no relative pose explains: the network's own E may
    # give none (pose_ok false, host/match/pose_check.h), and the example says so.
    assert lines[3].startswith("OANet alone") and ("rotation" in lines[3] or
                                                   lines[3].endswith("no pose")), done.stdout
