#!/usr/bin/env python3
"""Time OANet in PyTorch beside `oanet bench model --device cpu`, in one run, on the same cores.

The network is built here from this project's description of the published model
(../shared/reference/oanet-implementation.md and docs/: PointCN, diff_pool, OAFilter,
diff_unpool, OANBlock, the weighted eight-point step, episym and the losses), with the state-dict
names of the published code, so a parity fixture's weights load into it as they are. Before
timing, it runs a fixture's batch in float64 and checks every group against the fixture's float64
answers to check-parity's double tolerance (1e-7); a failure stops the script (exit 1): a model
that differs from the fixture's times something else. The float32 model's errors are printed
beside the rule check-parity applies to a float32 implementation (3x the published code's own
float32 error, never below 1e-6).

Timing: eval forward (no_grad) and forward + backward (training mode, the losses of every stage,
backward) at B 1 and B 8 (--batches), N 2000, with the default fixture's weights (the published
default configuration) or the default configuration with random weights when the shared fixtures
are absent; torch and `oanet bench model --json` alternate --rounds times, each round the median of
--repeats passes, and the table gives the median over the rounds and the range. The BLAS torch
loaded is printed (torch.__config__.show(), the BLAS libraries mapped into this process and
OpenBLAS's own openblas_get_config of the one torch calls): every figure depends on it. The anchor
is PyTorch on OpenBLAS: where torch's BLAS is another (Debian's reference libblas3 unless the
libblas.so.3 alternative points at OpenBLAS), the script checks the fixture, then exits 77
without timing.

Needs torch and h5py (Debian: python3-torch python3-h5py); neither is a dependency of the
project, and without them the script prints why and exits 0.
"""
import argparse
import ctypes
import json
import os
import statistics
import subprocess
import sys
import time

try:
    import h5py
    import numpy as np
    import torch
    import torch.nn as nn
except ImportError as error:  # optional: the suite never needs torch
    print(f"bench_pytorch: skipped ({error}; install python3-torch python3-h5py)")
    sys.exit(0)

SKIPPED = 77  # torch runs, but not on OpenBLAS: nothing to compare against (the tests skip)
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DEFAULT_FIXTURE = os.path.join(ROOT, "..", "shared", "fixtures", "oanet-parity",
                               "default_seed0_B2_N1000.h5")
TINY_FIXTURE = os.path.join(ROOT, "tests", "data", "tiny_C32_K16_seed2_B2_N200.h5")


# --- the network, as docs/ and the implementation report describe it -------------------------

class PointCN(nn.Module):
    """IN -> BN -> ReLU -> conv, twice, plus the identity or a 1x1 conv shortcut."""

    def __init__(self, channels, out_channels=None):
        super().__init__()
        out_channels = out_channels or channels
        self.shot_cut = nn.Conv2d(channels, out_channels, 1) if out_channels != channels else None
        self.conv = nn.Sequential(
            nn.InstanceNorm2d(channels, eps=1e-3), nn.BatchNorm2d(channels), nn.ReLU(),
            nn.Conv2d(channels, out_channels, 1),
            nn.InstanceNorm2d(out_channels, eps=1e-3), nn.BatchNorm2d(out_channels), nn.ReLU(),
            nn.Conv2d(out_channels, out_channels, 1))

    def forward(self, x):
        return self.conv(x) + (self.shot_cut(x) if self.shot_cut is not None else x)


class Transpose(nn.Module):
    def forward(self, x):
        return x.transpose(1, 2)


class OAFilter(nn.Module):
    """Per-cluster unit, the cluster-mixing unit over the transposed map, a last unit."""

    def __init__(self, channels, clusters):
        super().__init__()
        self.conv1 = nn.Sequential(nn.InstanceNorm2d(channels, eps=1e-3),
                                   nn.BatchNorm2d(channels), nn.ReLU(),
                                   nn.Conv2d(channels, channels, 1), Transpose())
        self.conv2 = nn.Sequential(nn.BatchNorm2d(clusters), nn.ReLU(),
                                   nn.Conv2d(clusters, clusters, 1))
        self.conv3 = nn.Sequential(Transpose(), nn.InstanceNorm2d(channels, eps=1e-3),
                                   nn.BatchNorm2d(channels), nn.ReLU(),
                                   nn.Conv2d(channels, channels, 1))

    def forward(self, x):
        h = self.conv1(x)
        return self.conv3(h + self.conv2(h)) + x


def embedding(channels, clusters):
    return nn.Sequential(nn.InstanceNorm2d(channels, eps=1e-3), nn.BatchNorm2d(channels),
                         nn.ReLU(), nn.Conv2d(channels, clusters, 1))


class DiffPool(nn.Module):
    def __init__(self, channels, clusters):
        super().__init__()
        self.conv = embedding(channels, clusters)

    def forward(self, x):  # softmax over the points; the un-normalized input pooled
        s = torch.softmax(self.conv(x), dim=2).squeeze(3)
        return torch.matmul(x.squeeze(3), s.transpose(1, 2)).unsqueeze(3)


class DiffUnpool(nn.Module):
    def __init__(self, channels, clusters):
        super().__init__()
        self.conv = embedding(channels, clusters)

    def forward(self, x_up, x_down):  # softmax over the clusters
        s = torch.softmax(self.conv(x_up), dim=1).squeeze(3)
        return torch.matmul(x_down.squeeze(3), s).unsqueeze(3)


def weighted_eight_point(xs, logits):
    """e_hat (B x 9, unit norm) from XwX accumulated and solved in double, as this project does."""
    w = torch.relu(torch.tanh(logits)).double()
    x1, y1, x2, y2 = (xs[:, 0, :, i].double() for i in range(4))
    ones = torch.ones_like(x1)
    x = torch.stack([x2 * x1, x2 * y1, x2, y2 * x1, y2 * y1, y2, x1, y1, ones], dim=-1)
    xwx = torch.matmul(x.transpose(1, 2), w.unsqueeze(-1) * x)
    _, vectors = torch.linalg.eigh(xwx)
    e = vectors[:, :, 0]
    return (e / e.norm(dim=1, keepdim=True)).to(logits.dtype)


def episym(x1, x2, e):
    """Symmetric epipolar distance of B x N correspondences (x1, x2: B x N x 2), eps 1e-15."""
    f = e.reshape(-1, 1, 3, 3)
    h1 = torch.cat([x1, torch.ones_like(x1[..., :1])], dim=-1).unsqueeze(-1)  # B x N x 3 x 1
    h2 = torch.cat([x2, torch.ones_like(x2[..., :1])], dim=-1).unsqueeze(-1)
    f_x1 = torch.matmul(f, h1).squeeze(-1)
    ft_x2 = torch.matmul(f.transpose(2, 3), h2).squeeze(-1)
    x2_f_x1 = (h2.squeeze(-1) * f_x1).sum(-1)
    return x2_f_x1 ** 2 * (1.0 / (f_x1[..., 0] ** 2 + f_x1[..., 1] ** 2 + 1e-15) +
                           1.0 / (ft_x2[..., 0] ** 2 + ft_x2[..., 1] ** 2 + 1e-15))


class OANBlock(nn.Module):
    def __init__(self, channels, input_channels, depth, clusters):
        super().__init__()
        half = depth // 2
        self.conv1 = nn.Conv2d(input_channels, channels, 1)
        self.l1_1 = nn.Sequential(*[PointCN(channels) for _ in range(half)])
        self.down1 = DiffPool(channels, clusters)
        self.l2 = nn.Sequential(*[OAFilter(channels, clusters) for _ in range(half)])
        self.up1 = DiffUnpool(channels, clusters)
        self.l1_2 = nn.Sequential(PointCN(2 * channels, channels),
                                  *[PointCN(channels) for _ in range(half - 1)])
        self.output = nn.Conv2d(channels, 1, 1)

    def forward(self, data, xs):
        x1_1 = self.l1_1(self.conv1(data))
        x2 = self.l2(self.down1(x1_1))
        out = self.l1_2(torch.cat([x1_1, self.up1(x1_1, x2)], dim=1))
        logits = self.output(out).squeeze(3).squeeze(1)
        e_hat = weighted_eight_point(xs, logits)
        residual = episym(xs[:, 0, :, :2], xs[:, 0, :, 2:], e_hat)
        return logits, e_hat, residual


class OANet(nn.Module):
    def __init__(self, config):
        super().__init__()
        c, k, s = config["net_channels"], config["clusters"], config["side_channels"]
        depth = config["net_depth"] // (config["iter_num"] + 1)
        self.weights_init = OANBlock(c, 4 + s, depth, k)
        self.weights_iter = nn.ModuleList(
            [OANBlock(c, 6 + s, depth, k) for _ in range(config["iter_num"])])

    def forward(self, xs, sides=None):
        data = xs.transpose(1, 3)  # B x 4 x N x 1
        if sides is not None:
            data = torch.cat([data, sides.transpose(1, 2).unsqueeze(3)], dim=1)
        outputs = [self.weights_init(data, xs)]
        for block in self.weights_iter:
            logits, _, residual = outputs[-1]
            stage_in = torch.cat([data, residual.detach().unsqueeze(1).unsqueeze(3),
                                  torch.relu(torch.tanh(logits)).detach().unsqueeze(1)
                                  .unsqueeze(3)], dim=1)
            outputs.append(block(stage_in, xs))
        return outputs


def stage_losses(logits, e_hat, ys, virt, config, geometry_active):
    """(classif, geo, loss) of one stage: balanced -log(sigmoid) and the clamped episym loss."""
    positive = (ys < config["obj_geod_th"]).float()
    negative = 1.0 - positive
    sign = 2.0 * positive - 1.0
    point_loss = -torch.log(torch.sigmoid(sign * logits) + np.finfo(float).eps)
    n_pos = torch.relu(positive.sum(1) - 1.0) + 1.0
    n_neg = torch.relu(negative.sum(1) - 1.0) + 1.0
    classif = torch.mean(0.5 * (point_loss * positive).sum(1) / n_pos +
                         0.5 * (point_loss * negative).sum(1) / n_neg)
    classif = config["loss_classif"] * classif
    geo = torch.zeros((), dtype=classif.dtype)
    if geometry_active:
        distance = episym(virt[..., :2], virt[..., 2:], e_hat)
        geo = config["loss_essential"] * torch.clamp(distance, max=config["geo_loss_margin"]).mean()
    return classif, geo, classif + geo


# --- the fixture check -------------------------------------------------------------------------

def read_fixture(path):
    with h5py.File(path, "r") as f:
        config = {k: (v.item() if hasattr(v, "item") else v) for k, v in f["config"].attrs.items()}
        params = {name: np.array(f["params"][name]) for name in f["params"]}
        inputs = {name: np.array(f["inputs"][name]) for name in f["inputs"]}
        answers = {}
        f.visititems(lambda name, obj: answers.__setitem__(name, np.array(obj))
                     if isinstance(obj, h5py.Dataset) and name.split("/")[0] in
                     ("eval", "train") else None)
        train_attrs = dict(f["train"].attrs)
        published = dict(f["float32_error_of_reference_code"].attrs)
    for key in ("net_channels", "clusters", "net_depth", "iter_num", "side_channels"):
        config[key] = int(config[key])
    return config, params, inputs, answers, train_attrs, published


def load_model(config, params):
    model = OANet(config)
    state = {name: torch.from_numpy(value) for name, value in params.items()}
    model.load_state_dict(state, strict=True)
    return model


def relative_error(ours, reference, floor=0.0):
    ours, reference = np.asarray(ours, np.float64), np.asarray(reference, np.float64)
    scale = max(np.abs(reference).max(initial=0.0), floor)
    return 0.0 if scale == 0 else float(np.abs(ours - reference).max(initial=0.0) / scale)


def e_hat_error(ours, reference):  # up to sign per sample
    ours = np.asarray(ours, np.float64).copy()
    for s in range(ours.shape[0]):
        if np.abs(ours[s] + reference[s]).max() < np.abs(ours[s] - reference[s]).max():
            ours[s] = -ours[s]
    return relative_error(ours, reference)


def structurally_zero(name):
    return (".l1_1." in name or ".l1_2." in name or ".down1." in name) and \
        name.endswith(".conv.3.bias")


def fixture_errors(path, dtype):
    """Every group's error against the fixture's float64 answers, with |dtype|'s tolerance
    (check-parity's: 1e-7 in double; in float 3x the published code's float32 error, at least
    1e-6): [(group, error, tolerance)]."""
    config, params, inputs, answers, train_attrs, published = read_fixture(path)
    model = load_model(config, params).to(dtype)
    xs = torch.from_numpy(inputs["xs"]).to(dtype)
    sides = torch.from_numpy(inputs["sides"]).to(dtype) if config["side_channels"] > 0 else None
    ys = torch.from_numpy(inputs["ys"])[..., 0].to(dtype)
    virt = torch.from_numpy(inputs["virtPts"]).to(dtype)
    stages = config["iter_num"] + 1
    groups = {}
    model.eval()
    with torch.no_grad():
        out = model(xs, sides)
    groups["eval/logits"] = max(relative_error(out[i][0], answers[f"eval/logits_{i}"])
                                for i in range(stages))
    groups["eval/e_hat"] = max(e_hat_error(out[i][1], answers[f"eval/e_hat_{i}"])
                               for i in range(stages))
    model.train()
    out = model(xs, sides)
    groups["train/logits"] = max(relative_error(out[i][0].detach(), answers[f"train/logits_{i}"])
                                 for i in range(stages))
    groups["train/e_hat"] = max(e_hat_error(out[i][1].detach(), answers[f"train/e_hat_{i}"])
                                for i in range(stages))
    total = 0
    loss_error = 0.0
    for i in range(stages):
        classif, geo, loss = stage_losses(out[i][0], out[i][1], ys, virt, config, True)
        total = total + loss
        for name, value in (("classif", classif), ("geo", geo), ("loss", loss)):
            reference = float(train_attrs[f"{name}_{i}"])
            loss_error = max(loss_error, abs(float(value) - reference) / abs(reference))
    loss_error = max(loss_error, abs(float(total) - float(train_attrs["loss_total"])) /
                     abs(float(train_attrs["loss_total"])))
    groups["train/losses"] = loss_error
    total.backward()
    named = dict(model.named_parameters())
    largest = max(np.abs(answers[f"train/grads/{n}"]).max() for n in named)
    prefixes = ["weights_init"] + [f"weights_iter.{i}" for i in range(config["iter_num"])]
    for prefix in prefixes:
        errors = [relative_error(p.grad, answers[f"train/grads/{n}"],
                                 1e-3 * largest if structurally_zero(n) else 0.0)
                  for n, p in named.items() if n.startswith(prefix + ".")]
        groups[f"train/grads/{prefix}"] = max(errors)
        groups[f"train/grads/{prefix}:median"] = float(np.median(errors))
    buffers = dict(model.named_buffers())
    groups["train/running_after"] = max(
        relative_error(buffers[n], answers[f"train/running_after/{n}"])
        for n in buffers
        if f"train/running_after/{n}" in answers and not n.endswith("num_batches_tracked"))
    double = dtype == torch.float64
    return [(name, error, 1e-7 if double else max(3.0 * float(published[name]), 1e-6))
            for name, error in groups.items()]


def check_fixture(path):
    """The model in float64 must reproduce the fixture's answers to check-parity's double
    tolerance (exit 1 otherwise: a model that differs from the fixture's times something else);
    in float32, what it is timed in, its errors are printed beside the float rule. A float32
    group over the rule is float32 rounding, not a different model (docs/numerics.md: the default
    fixture's eval/e_hat sits on the noise floor, and PyTorch on OpenBLAS lands above it)."""
    name = os.path.basename(path)
    rows = fixture_errors(path, torch.float64)
    failed = [group for group, error, tolerance in rows if not error <= tolerance]
    print(f"PyTorch model in float64 against {name} (check-parity's double tolerance):")
    for group, error, tolerance in rows:
        print(f"  {group:36s} {error:.3e}  tolerance {tolerance:.3e}  "
              f"{'pass' if error <= tolerance else 'FAIL'}")
    if failed:
        print("bench_pytorch: the PyTorch model does not reproduce the fixture; not timing it")
        sys.exit(1)
    print(f"PyTorch model in float32 against {name} (the check-parity float rule):")
    for group, error, tolerance in fixture_errors(path, torch.float32):
        print(f"  {group:36s} {error:.3e}  tolerance {tolerance:.3e}  "
              f"{'pass' if error <= tolerance else 'over 3x'}")
    config, params, _, _, _, _ = read_fixture(path)
    return config, params


# --- timing ------------------------------------------------------------------------------------

def random_inputs(batch, points, seed):
    generator = torch.Generator().manual_seed(seed)
    xs = torch.rand(batch, 1, points, 4, generator=generator) * 2 - 1
    ys = torch.rand(batch, points, generator=generator) * 2e-4
    virt = torch.rand(batch, 400, 4, generator=generator) * 2 - 1
    return xs, ys, virt


def median_seconds(repeats, run):
    """(wall, process CPU) seconds, each the median of |repeats| runs after a warm-up; the CPU
    time is every thread's, as `oanet bench model` reports it."""
    run()  # warm-up
    wall, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        run()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu)


def time_torch(model, config, batch, points, repeats):
    xs, ys, virt = random_inputs(batch, points, 7)

    def forward():
        model.eval()
        with torch.no_grad():
            model(xs)

    def forward_backward():
        model.train()
        model.zero_grad(set_to_none=True)
        out = model(xs)
        total = sum(stage_losses(o[0], o[1], ys, virt, config, True)[2] for o in out)
        total.backward()

    return median_seconds(repeats, forward), median_seconds(repeats, forward_backward)


def time_oanet(oanet, batches, points, repeats, threads, networks):
    command = [oanet, "bench", "model", "--device", "cpu", "--json", "--batches",
               ",".join(map(str, batches)), "--points", str(points), "--repeats", str(repeats),
               "--threads", str(threads), "--cpu-precision", ",".join(networks)]
    report = json.loads(subprocess.run(command, check=True, capture_output=True,
                                       text=True).stdout)
    return report, {(r["precision"], r["batch"]): ((r["forward_s"], r["forward_cpu_s"]),
                                                   (r["forward_backward_s"],
                                                    r["forward_backward_cpu_s"]))
                    for r in report["runs"]}


def loaded_blas():
    """The BLAS and LAPACK libraries mapped into this process (paths resolved, so Debian's
    alternatives show where libblas.so.3 really points)."""
    with open("/proc/self/maps") as maps:
        paths = {line.split()[-1] for line in maps if "/" in line.split()[-1]}
    names = ("blas", "lapack", "mkl", "openblas")
    return sorted(p for p in paths if any(n in os.path.basename(p).lower() for n in names))


def openblas_config():
    """OpenBLAS's own description of the BLAS torch calls (openblas_get_config and the kernel),
    or None when the library behind torch's sgemm is not OpenBLAS. Torch is made to run one
    float product first, so the library that serves it is the one mapped."""
    torch.mm(torch.ones(64, 64), torch.ones(64, 64))
    for path in (p for p in loaded_blas() if "lapack" not in os.path.basename(p)):
        try:
            library = ctypes.CDLL(path)
            library.openblas_get_config.restype = ctypes.c_char_p
            library.openblas_get_corename.restype = ctypes.c_char_p
        except (OSError, AttributeError):
            continue
        return (f"{library.openblas_get_config().decode()}, kernel "
                f"{library.openblas_get_corename().decode()} ({path})")
    return None


def summary(values):
    return f"{statistics.median(values) * 1e3:8.1f} ({min(values) * 1e3:.0f}-" \
           f"{max(values) * 1e3:.0f})"


def main():
    sys.stdout.reconfigure(line_buffering=True)  # progress shows in a log as it happens
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--oanet", default=os.path.join(ROOT, "build", "oanet"))
    parser.add_argument("--fixture", help="parity fixture whose weights are timed "
                        "(default: the default-size one under ../shared, else the tiny one, "
                        "checked only)")
    parser.add_argument("--batches", default="1,8")
    parser.add_argument("--points", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=5, help="alternations of torch and oanet")
    parser.add_argument("--repeats", type=int, default=3, help="timed passes per round (median)")
    parser.add_argument("--threads", type=int, default=os.cpu_count())
    parser.add_argument("--cpu-precision", default="fast,float",
                        help="oanet's networks: fast (the fast CPU network), float (the CPU "
                        "reference)")
    args = parser.parse_args()
    networks = args.cpu_precision.split(",")
    if "fast" not in networks or not set(networks) <= {"fast", "float"}:
        parser.error("--cpu-precision: fast, optionally with float")
    batches = [int(b) for b in args.batches.split(",")]

    torch.set_num_threads(args.threads)
    print(torch.__config__.show())
    print("BLAS/LAPACK libraries loaded by torch:", ", ".join(loaded_blas()) or "none found")
    blas = openblas_config()
    print("torch's BLAS:", blas or "not OpenBLAS")
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; OPENBLAS_CORETYPE="
          f"{os.environ.get('OPENBLAS_CORETYPE', '(unset)')}\n")

    fixture = args.fixture or (DEFAULT_FIXTURE if os.path.exists(DEFAULT_FIXTURE)
                               else TINY_FIXTURE)
    config, params = check_fixture(fixture)
    if blas is None:  # the anchor is PyTorch on an optimized BLAS; anything else is not it
        print("bench_pytorch: torch does not call OpenBLAS here (Debian: install "
              "libopenblas0-pthread and point the libblas.so.3 alternative at it); not timing")
        sys.exit(SKIPPED)
    if config["net_channels"] != 128 or config["clusters"] != 500 or config["net_depth"] != 12:
        print(f"\n{os.path.basename(fixture)} is not the default configuration: timing the "
              "default model with random weights")
        config = dict(config, net_channels=128, clusters=500, net_depth=12, iter_num=1,
                      side_channels=0)
        model = OANet(config)
    else:
        model = load_model(config, params)

    kinds = ("wall", "cpu")
    torch_times = {(b, p, k): [] for b in batches for p in ("forward", "train") for k in kinds}
    oanet_times = {(prec, b, p, k): [] for prec in networks for b in batches
                   for p in ("forward", "train") for k in kinds}
    report = {}
    loads = []  # the 1-minute load average after each side of each round: the machine is shared
    for _ in range(args.rounds):
        for b in batches:
            for p, seconds in zip(("forward", "train"),
                                  time_torch(model, config, b, args.points, args.repeats)):
                for k, value in zip(kinds, seconds):
                    torch_times[(b, p, k)].append(value)
        loads.append(os.getloadavg()[0])
        report, runs = time_oanet(args.oanet, batches, args.points, args.repeats, args.threads,
                                  networks)
        for (precision, b), passes in runs.items():
            for p, seconds in zip(("forward", "train"), passes):
                for k, value in zip(kinds, seconds):
                    oanet_times[(precision, b, p, k)].append(value)
        loads.append(os.getloadavg()[0])
        print(f"round {len(loads) // 2}: load average {loads[-2]:.1f} after PyTorch, "
              f"{loads[-1]:.1f} after oanet")

    print(f"\nN {args.points}, {args.threads} threads, {args.rounds} alternating rounds of "
          f"{args.repeats} passes; ms, median over the rounds (range); load average "
          f"{min(loads):.1f}-{max(loads):.1f}; OMP_WAIT_POLICY="
          f"{os.environ.get('OMP_WAIT_POLICY', '(unset)')}")
    print(f"PyTorch: {blas}; {torch.get_num_threads()} threads")
    print(f"oanet: {report.get('blas', '?')}; products split over {report.get('gemm_threads', '?')}"
          " threads")
    for k, title in (("wall", "wall time"), ("cpu", "process CPU time, all threads")):
        print(f"\n{title}:")
        print(f"{'pass':24s} {'B':>3s} {'PyTorch':>20s} {'oanet fast':>20s} "
              f"{'oanet reference':>20s} {'PyTorch/fast':>13s}")
        for b in batches:
            for p, label in (("forward", "eval forward"), ("train", "forward + backward")):
                t, fast = torch_times[(b, p, k)], oanet_times[("fast", b, p, k)]
                ref = oanet_times.get(("float", b, p, k))
                print(f"{label:24s} {b:3d} {summary(t):>20s} {summary(fast):>20s} "
                      f"{summary(ref) if ref else '-':>20s} "
                      f"{statistics.median(t) / statistics.median(fast):12.2f}x")

if __name__ == "__main__":
    main()
