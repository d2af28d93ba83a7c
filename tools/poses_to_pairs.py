#!/usr/bin/env python3
"""A photo collection's calibrated poses as a ground-truth pairs file.

  tools/poses_to_pairs.py [--max-rotation DEG] [--max-pairs-per-image N] [--group REGEX]
                          POSES.txt OUT_PAIRS.txt

POSES.txt is the poses.txt of ../shared/data/photos (README there): one line per image,
`name fx fy cx cy qw qx qy qz tx ty tz`, world-to-camera X_cam = R(q) X_world + t, OpenCV frame,
K in pixel-centres-at-integers coordinates. OUT_PAIRS.txt gets the pairs i < j (in the file's
order) in the 38-token pairs format (docs/data.md, `oanet dump`) with T_0to1 = [R1 R0^T,
t1 - R1 R0^T t0], except pairs whose camera centres coincide (no epipolar geometry; the rig's
repeated captures), which are counted on stderr. The selection, for `oanet dump` of the file:
--max-rotation keeps the pairs that turn by at most DEG (default: all); --max-pairs-per-image
keeps, image by image, its N pairs of least rotation (the poses' stand-in for COLMAP's most
shared points; default: all), a pair staying when either image keeps it; --group REGEX pairs
only images whose names give the same first group (a rig's captures of different objects).
`oanet colmap-compare MODEL OUT_PAIRS.txt` compares a reconstruction with the full file.
Standard library only. Errors name the file and line, exit 3.
"""
import argparse
import re
import math
import os
import sys


class InputError(Exception):
    pass


def rotation(q, where):
    norm = math.sqrt(sum(v * v for v in q))
    if abs(norm - 1) > 1e-3:
        raise InputError(f"{where}: the quaternion has norm {norm:.6g}, not 1")
    w, x, y, z = (v / norm for v in q)
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def read_poses(path):
    poses = []
    seen = set()
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            tokens = line.split()
            if not tokens or tokens[0].startswith("#"):
                continue
            where = f"{path}:{number}"
            if len(tokens) != 12:
                raise InputError(f"{where}: {len(tokens)} fields, expected 12 "
                                 "(name fx fy cx cy qw qx qy qz tx ty tz)")
            try:
                values = [float(v) for v in tokens[1:]]
            except ValueError as e:
                raise InputError(f"{where}: {e}") from None
            if not all(math.isfinite(v) for v in values):
                raise InputError(f"{where}: a value is not finite")
            fx, fy, cx, cy = values[:4]
            if fx <= 0 or fy <= 0:
                raise InputError(f"{where}: the focal lengths must be positive")
            if tokens[0] in seen:
                raise InputError(f"{where}: image {tokens[0]} is listed twice")
            seen.add(tokens[0])
            poses.append((tokens[0], [fx, 0, cx, 0, fy, cy, 0, 0, 1],
                          rotation(values[4:8], where), values[8:11]))
    if len(poses) < 2:
        raise InputError(f"{path}: fewer than 2 poses")
    return poses


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [list(row) for row in zip(*a)]


def apply(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def centre(pose):
    _, _, R, t = pose
    return [-c for c in apply(transpose(R), t)]


def rotation_deg(R):
    cosine = (R[0][0] + R[1][1] + R[2][2] - 1) / 2
    return math.degrees(math.acos(max(-1.0, min(1.0, cosine))))


def group_of(name, pattern):
    if pattern is None:
        return ""
    match = pattern.search(name)
    if match is None or not match.groups():
        raise InputError(f"image {name}: --group {pattern.pattern} does not match it with a group")
    return match.group(1)


def main(argv):
    parser = argparse.ArgumentParser(prog="tools/poses_to_pairs.py")
    parser.add_argument("poses")
    parser.add_argument("pairs")
    parser.add_argument("--max-rotation", type=float, default=180.0)
    parser.add_argument("--max-pairs-per-image", type=int, default=0)
    parser.add_argument("--group", default=None)
    args = parser.parse_args(argv[1:])
    if not 0 < args.max_rotation <= 180 or args.max_pairs_per_image < 0:
        print("poses_to_pairs: --max-rotation must be in (0, 180] and --max-pairs-per-image >= 0",
              file=sys.stderr)
        return 2
    try:
        pattern = re.compile(args.group) if args.group is not None else None
        poses = read_poses(args.poses)
        groups = [group_of(p[0], pattern) for p in poses]
    except (InputError, OSError, UnicodeDecodeError, re.error) as e:
        print(f"poses_to_pairs: {e}", file=sys.stderr)
        return 3
    centres = [centre(p) for p in poses]
    extent = max(math.dist(a, b) for a in centres for b in centres)
    candidates, coincident = [], 0
    for i, (name0, K0, R0, t0) in enumerate(poses):
        for j in range(i + 1, len(poses)):
            name1, K1, R1, t1 = poses[j]
            if groups[i] != groups[j]:
                continue
            if math.dist(centres[i], centres[j]) <= 1e-6 * extent:
                coincident += 1
                continue
            R = matmul(R1, transpose(R0))
            angle = rotation_deg(R)
            if angle > args.max_rotation:
                continue
            t = [a - b for a, b in zip(t1, apply(R, t0))]
            T = R[0] + [t[0]] + R[1] + [t[1]] + R[2] + [t[2]] + [0, 0, 0, 1]
            candidates.append((i, j, angle, " ".join([name0, name1, "0", "0"] +
                               [repr(float(v)) for v in K0 + K1 + T]) + "\n"))
    keep = set(range(len(candidates)))
    if args.max_pairs_per_image > 0:
        keep = set()
        for image in range(len(poses)):
            mine = sorted((c[2], k) for k, c in enumerate(candidates) if image in c[:2])
            keep.update(k for _, k in mine[:args.max_pairs_per_image])
    lines = [c[3] for k, c in enumerate(candidates) if k in keep]
    # Written whole or not at all: a temporary renamed over the output.
    temporary = args.pairs + ".tmp"
    with open(temporary, "w", encoding="utf-8") as f:
        f.writelines(lines)
        f.flush()
        os.fsync(f.fileno())
    os.replace(temporary, args.pairs)
    print(f"poses_to_pairs: {len(lines)} pairs of {len(poses)} images to {args.pairs}"
          f" ({coincident} pairs with coinciding centres left out)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
