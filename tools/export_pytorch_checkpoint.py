#!/usr/bin/env python3
"""Convert an oanet-vk HDF5 checkpoint into a PyTorch checkpoint for the published OANet code.

Output: a dict like the published train.py saves ('epoch' = global_step, 'state_dict',
'best_acc', 'optimizer'), loadable with model.load_state_dict(ckpt['state_dict']) (strict) and
optimizer.load_state_dict(ckpt['optimizer']) for torch.optim.Adam over model.parameters().

The optimizer's state is indexed by position in model.parameters(), so the parameters are listed
in the published modules' registration order: per OANBlock conv1, down1, up1, l1_1, l1_2, l2,
output (the block lists become nn.Sequential only at the end of its constructor), and in
PointCN shot_cut before conv. The state dict is written in the same order.

Needs torch and h5py (Debian: python3-torch python3-h5py). They are optional for the project:
the C++ build never uses this script, and without torch it cannot run (only --help works).
"""
import argparse
import collections
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pytorch_checkpoint_checks import (CheckpointError, UsageError, check_config,  # noqa
                                       check_positive_finite, check_state_dict, check_values,
                                       run_checked, write_atomically)


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="oanet-vk HDF5 checkpoint")
    parser.add_argument("pth", help="PyTorch checkpoint to write")
    parser.add_argument("--lr", type=float, default=1e-3, help="Adam learning rate (1e-3)")
    parser.add_argument("--betas", type=float, nargs=2, default=(0.9, 0.999))
    parser.add_argument("--eps", type=float, default=1e-8)
    return parser.parse_args()


def check_options(args):
    """Adam's settings as torch.optim.Adam requires them (it would take a NaN rate as given)."""
    check_positive_finite(args.lr, "--lr")
    check_positive_finite(args.eps, "--eps")
    for beta in args.betas:
        if not 0 <= beta < 1:
            raise UsageError(f"--betas {args.betas[0]} {args.betas[1]}: each must be in [0, 1)")


def batchnorm(prefix):
    """(name, is_parameter) of a BatchNorm: weight and bias are parameters, the rest buffers."""
    return [(prefix + s, s in (".weight", ".bias"))
            for s in (".weight", ".bias", ".running_mean", ".running_var", ".num_batches_tracked")]


def conv(prefix):
    return [(prefix + ".weight", True), (prefix + ".bias", True)]


def pointcn(prefix, has_shortcut):
    names = conv(prefix + ".shot_cut") if has_shortcut else []
    return names + batchnorm(prefix + ".conv.1") + conv(prefix + ".conv.3") + \
        batchnorm(prefix + ".conv.5") + conv(prefix + ".conv.7")


def stage_names(prefix, blocks):
    """(name, is_parameter) of one OANBlock in registration order."""
    names = conv(prefix + "conv1")
    for pool in ("down1", "up1"):
        names += batchnorm(f"{prefix}{pool}.conv.1") + conv(f"{prefix}{pool}.conv.3")
    for i in range(blocks):
        names += pointcn(f"{prefix}l1_1.{i}", False)
    for i in range(blocks):
        names += pointcn(f"{prefix}l1_2.{i}", i == 0)
    for i in range(blocks):
        p = f"{prefix}l2.{i}"
        names += batchnorm(p + ".conv1.1") + conv(p + ".conv1.3") + batchnorm(p + ".conv2.0") + \
            conv(p + ".conv2.2") + batchnorm(p + ".conv3.2") + conv(p + ".conv3.4")
    return names + conv(prefix + "output")


def model_names(config):
    blocks = config["net_depth"] // (config["iter_num"] + 1) // 2
    names = stage_names("weights_init.", blocks)
    for i in range(config["iter_num"]):
        names += stage_names(f"weights_iter.{i}.", blocks)
    return names


def integer_attribute(attributes, name, where):
    """A non-negative integer attribute, stored as one value."""
    value = attributes.get(name)
    if value is None or getattr(value, "shape", ()) not in ((), (1,)):
        raise CheckpointError(f"{where}: attribute '{name}' is missing or not one value")
    number = float(value if getattr(value, "shape", ()) == () else value[0])
    if not number.is_integer() or number < 0:
        raise CheckpointError(f"{where}: attribute '{name}' is {number}, not a step count")
    return int(number)


def main():
    args = parse_args()
    check_options(args)
    try:
        import h5py
        import numpy as np
        import torch
    except ImportError as error:
        sys.exit(f"{error}: this tool needs torch and h5py (Debian: python3-torch python3-h5py)")

    with h5py.File(args.checkpoint, "r") as f:
        file_format = f.attrs.get("format", b"")  # C++ writes fixed-length ASCII: bytes here
        if isinstance(file_format, bytes):
            file_format = file_format.decode()
        if file_format != "oanet-vk checkpoint":
            raise CheckpointError(f"{args.checkpoint} is not an oanet-vk checkpoint")
        if "config" not in f or "state_dict" not in f or "optimizer" not in f:
            raise CheckpointError(f"{args.checkpoint}: /config, /state_dict or /optimizer is "
                                  f"missing; the checkpoint is incomplete")
        config = check_config(dict(f["config"].attrs), args.checkpoint)
        names = model_names(config)
        arrays = {name: np.asarray(f["state_dict"][name][()]) for name in f["state_dict"]}
        check_state_dict(arrays, [name for name, _ in names], config, args.checkpoint)

        def tensor(array):  # scalars (num_batches_tracked) become 0-dim tensors
            return torch.as_tensor(np.asarray(array))

        state = collections.OrderedDict((name, tensor(arrays[name])) for name, _ in names)
        parameters = [name for name, is_parameter in names if is_parameter]
        step = integer_attribute(f["optimizer"].attrs, "step", args.checkpoint)
        moments = {}
        if "exp_avg" in f["optimizer"]:
            for i, name in enumerate(parameters):
                m = np.asarray(f["optimizer/exp_avg"][name][()])
                v = np.asarray(f["optimizer/exp_avg_sq"][name][()])
                check_values(m, "optimizer/exp_avg/" + name, args.checkpoint)
                check_values(v, "optimizer/exp_avg_sq/" + name, args.checkpoint,
                             non_negative=True)
                moments[i] = {"step": torch.tensor(float(step)), "exp_avg": tensor(m),
                              "exp_avg_sq": tensor(v)}
        numbers = f["metadata/numbers"].attrs if "metadata/numbers" in f else {}
        best_acc = float(numbers["best_acc"]) if "best_acc" in numbers else -1.0
        global_step = integer_attribute(f.attrs, "global_step", args.checkpoint)

    optimizer = {"state": moments,
                 "param_groups": [{"lr": args.lr, "betas": tuple(args.betas), "eps": args.eps,
                                   "weight_decay": 0, "amsgrad": False,
                                   "params": list(range(len(parameters)))}]}
    if not math.isfinite(best_acc):
        raise CheckpointError(f"{args.checkpoint}: metadata best_acc is {best_acc}, not finite")
    write_atomically(args.pth, lambda tmp: torch.save(
        {"epoch": global_step, "state_dict": state, "best_acc": best_acc, "optimizer": optimizer},
        tmp))
    print(f"{args.pth}: {len(state)} tensors, config {config}, epoch {global_step}, "
          f"Adam step {step}{'' if moments else ' (no optimizer state)'}")


if __name__ == "__main__":
    run_checked(main, "export_pytorch_checkpoint.py")
