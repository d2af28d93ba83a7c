"""The numpy path's overhead over the C++ Matcher: Matcher.filter (checks and copies of the numpy
arrays, the GIL released, the result's arrays) against Matcher::filter on the same input converted
once (Matcher._cpp_filter_seconds), alternately in one process on one matcher.

    PYTHONPATH=build/python python3 python/bench_overhead.py [--device vulkan] [--points 2000]

A forward of one pair (B 1) of N correspondences with the shipped model; prints both medians, the
overhead, and a bound on it measured within each call (docs/python.md, docs/PERFORMANCE.md).
"""
import argparse
import statistics
import time

import numpy as np

import oanet_vk


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--device", default="vulkan")
    parser.add_argument("--precision", default=None)
    parser.add_argument("--points", type=int, default=2000)
    parser.add_argument("--runs", type=int, default=15)
    a = parser.parse_args()
    matcher = oanet_vk.Matcher(device=a.device, precision=a.precision)
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 1000, (a.points, 4)).astype(np.float32)
    side = np.column_stack([rng.uniform(0.3, 1, a.points), rng.integers(0, 2, a.points)])
    side = np.ascontiguousarray(side[:, :len(matcher.side_channels)], np.float32)
    side = side if matcher.side_channels else None
    K = (800.0, 800.0, 500.0, 500.0)
    for _ in range(3):  # record the graphs of this shape, warm the caches
        matcher.filter(xy, K, K, side)
    numpy_path, cpp, outside = [], [], []
    for _ in range(a.runs):  # alternately, so that both see the same machine
        start = time.perf_counter()
        result = matcher.filter(xy, K, K, side)
        numpy_path.append(time.perf_counter() - start)
        # Within one call: everything but the network and the geometry, i.e. the numpy path
        # and the C++ Matcher's own input handling, a bound on the overhead free of the noise
        # between calls.
        library = (result.timings["network"] + result.timings["geometry"]) / 1e3
        outside.append(numpy_path[-1] - library)
        cpp += matcher._cpp_filter_seconds(xy, K, K, side, repeats=1)
    p, c = statistics.median(numpy_path), statistics.median(cpp)
    print(f"{matcher.device}; B 1, N {a.points}, {a.runs} alternating runs each")
    print(f"C++ Matcher::filter  median {c * 1e3:9.3f} ms  (min {min(cpp) * 1e3:.3f})")
    print(f"numpy Matcher.filter median {p * 1e3:9.3f} ms  (min {min(numpy_path) * 1e3:.3f})")
    paired = statistics.median(n - k for n, k in zip(numpy_path, cpp))
    print(f"overhead {100 * (p / c - 1):+.2f} % of the median ({(p - c) * 1e3:+.3f} ms); "
          f"median of the paired differences {paired * 1e3:+.3f} ms ({100 * paired / c:+.2f} %)")
    o = statistics.median(outside)
    print(f"within a call, outside the network and geometry: median {o * 1e3:.3f} ms "
          f"({100 * o / p:.3f} % of the call), max {max(outside) * 1e3:.3f} ms")


if __name__ == "__main__":
    main()
