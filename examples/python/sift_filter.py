"""Your own OpenCV SIFT matches through OANet, then RANSAC, next to the ratio test and RANSAC.

    PYTHONPATH=build/python python3 examples/python/sift_filter.py A.jpg B.jpg fx,fy,cx,cy [fx,fy,cx,cy]

OpenCV's Python module (Debian: python3-opencv) is needed here only; oanet_vk itself does not use
it. The matches are OpenCV's, not those of `oanet match`: nearest neighbours with the
distance ratio and the mutual check, which are also the side channels the shipped model takes.
Three ways to E and the pose are printed (docs/python.md):
  ratio test < 0.8, then RANSAC           the classic pipeline
  OANet (Matcher.filter), then RANSAC     RANSAC on the matches with logit > 0
  OANet alone                             the network's own weighted eight-point E
"""
import sys

import cv2
import numpy as np

import oanet_vk

RANSAC_THRESHOLD = 1e-3  # normalized image units, as `oanet match --ransac`
RANSAC_PROBABILITY = 0.999


def sift_matches(path0, path1, features=2000):
    """Every keypoint of image 0 to its nearest neighbour in image 1: N×4 pixel rows (x0, y0,
    x1, y1), the nearest / second-nearest distance ratio, and the mutual-nearest flag."""
    sift = cv2.SIFT_create(features)
    k0, d0 = sift.detectAndCompute(cv2.imread(path0, cv2.IMREAD_GRAYSCALE), None)
    k1, d1 = sift.detectAndCompute(cv2.imread(path1, cv2.IMREAD_GRAYSCALE), None)
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    back = {m.queryIdx: m.trainIdx for m in matcher.match(d1, d0)}
    rows, ratio, mutual = [], [], []
    for best, second in (p for p in matcher.knnMatch(d0, d1, k=2) if len(p) == 2):
        rows.append(k0[best.queryIdx].pt + k1[best.trainIdx].pt)
        ratio.append(best.distance / max(second.distance, 1e-12))
        mutual.append(1.0 if back.get(best.trainIdx) == best.queryIdx else 0.0)
    return np.float32(rows), np.float32(ratio), np.float32(mutual)


def normalized(points, K):
    fx, fy, cx, cy = K
    return np.column_stack([(points[:, 0] - cx) / fx, (points[:, 1] - cy) / fy]).astype(np.float64)


def ransac_pose(rows, keep, K0, K1):
    """E by RANSAC on the rows |keep| selects, and the pose: (inliers, R, t), or None."""
    p0, p1 = normalized(rows[keep, :2], K0), normalized(rows[keep, 2:], K1)
    if len(p0) < 5:
        return None
    E, mask = cv2.findEssentialMat(p0, p1, np.eye(3), cv2.RANSAC, RANSAC_PROBABILITY,
                                   RANSAC_THRESHOLD)
    if E is None or E.shape != (3, 3):
        return None
    _, R, t, _ = cv2.recoverPose(E, p0, p1, np.eye(3), mask=mask)
    return int(mask.sum()), R, t.ravel()


def describe(name, kept, pose):
    if pose is None:
        print(f"{name:40s} {kept:5d} matches kept, no pose")
        return
    inliers, R, t = pose
    angle = np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    ransac = f"{inliers:5d} RANSAC inliers" if inliers is not None else " " * 20
    print(f"{name:40s} {kept:5d} matches kept, {ransac}, rotation {angle:6.2f} deg, "
          f"t {np.array2string(t, precision=3, suppress_small=True)}")


def main(path0, path1, K0, K1):
    rows, ratio, mutual = sift_matches(path0, path1)
    matcher = oanet_vk.Matcher()  # the shipped model, on the device `oanet match` picks
    side_columns = {"ratio": ratio, "mutual": mutual}
    side = (np.column_stack([side_columns[c] for c in matcher.side_channels])
            if matcher.side_channels else None)
    result = matcher.filter(rows, K0, K1, side)
    print(f"{len(rows)} SIFT matches, OANet on {matcher.device}: {result.inliers} with logit > 0")
    ratio_test = ratio < 0.8
    describe("ratio test < 0.8, then RANSAC", int(ratio_test.sum()),
             ransac_pose(rows, ratio_test, K0, K1))
    describe("OANet (logit > 0), then RANSAC", result.inliers,
             ransac_pose(rows, result.inlier, K0, K1))
    describe("OANet alone (its E)", result.inliers,
             (None, result.R, result.t) if result.pose_ok else None)


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        sys.exit(__doc__)
    intrinsics = [tuple(float(v) for v in k.split(",")) for k in sys.argv[3:]]
    main(sys.argv[1], sys.argv[2], intrinsics[0], intrinsics[-1])
