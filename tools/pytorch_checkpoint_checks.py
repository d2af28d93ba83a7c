"""Checks of what tools/import_pytorch_checkpoint.py and tools/export_pytorch_checkpoint.py read:
a complete state dict with the shapes its config implies, a consistent config, finite values.
Every failure is a CheckpointError with a one-line message naming the file and the tensor;
run_checked() prints it and exits 3 (the oanet "bad input" code), never with a traceback; an
option out of range is a UsageError (exit 2), a failed write an OutputError (exit 3, saying so).
Outputs go through write_atomically(): a temporary next to the target, renamed over it, and
removed when anything fails.

Plain Python over arrays (anything numpy.asarray takes), so that it is independent of torch and
h5py, which the tools import themselves.
"""
import math
import os
import pickle
import re
import sys

EXIT_USAGE = 2
EXIT_BAD_INPUT = 3
CONFIG_KEYS = ("net_channels", "clusters", "net_depth", "iter_num", "side_channels")
# The bounds of host/core/config.h (kMaxNetChannels, kMaxClusters, kMaxNetDepth): a net_depth of
# 2^40 made the export build a name list that took 24 GB before anything was checked.
CONFIG_LIMITS = {"net_channels": 1 << 16, "clusters": 1 << 20, "net_depth": 1 << 12}


class CheckpointError(Exception):
    """A bad input file: the message names it and what is wrong."""


class UsageError(Exception):
    """An option out of its range."""


class OutputError(Exception):
    """The output could not be written: the message names it and the system's reason."""


def run_checked(main, tool):
    """Runs main(); a bad input, option or output is one line on stderr and exit 3 (2 for an
    option), never a traceback."""
    try:
        main()
    except UsageError as error:
        sys.exit(_report(tool, error, EXIT_USAGE))
    except (CheckpointError, OutputError) as error:
        sys.exit(_report(tool, error))
    except (OSError, EOFError, ValueError, KeyError, TypeError, RuntimeError,
            pickle.UnpicklingError) as error:
        # torch.load and h5py raise these on an empty, truncated or foreign file.
        sys.exit(_report(tool, f"cannot read the input: {type(error).__name__}: {error}"))


def _report(tool, message, code=EXIT_BAD_INPUT):
    print(f"{tool}: error: {str(message).splitlines()[0] if str(message) else 'unknown'}",
          file=sys.stderr)
    return code


def write_atomically(path, write):
    """write(temporary) makes the file; it is synced and renamed over |path|. On any failure the
    temporary is removed, |path| is left as it was, and an OutputError names |path|."""
    temporary = path + ".tmp"
    try:
        write(temporary)
        with open(temporary, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except (OSError, RuntimeError) as error:
        raise OutputError(f"cannot write {path}: {error}") from None
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def check_positive_finite(value, option):
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"{option} is {value}: it must be positive and finite")


def check_config(config, where):
    """Every /config value an exact integer in range, and a depth the stages can split."""
    for key in CONFIG_KEYS:
        if key not in config:
            raise CheckpointError(f"{where}: config '{key}' is missing")
        value = config[key]
        if isinstance(value, float) and not value.is_integer() or not _is_number(value):
            raise CheckpointError(f"{where}: config '{key}' is {value!r}, not an integer")
    c = {key: int(config[key]) for key in CONFIG_KEYS}
    for key, limit in CONFIG_LIMITS.items():
        if c[key] > limit:
            raise CheckpointError(f"{where}: config {key} {c[key]} is more than {limit}, the most "
                                  f"oanet-vk builds")
    if c["iter_num"] >= c["net_depth"]:
        raise CheckpointError(f"{where}: config iter_num {c['iter_num']} must be below net_depth "
                              f"{c['net_depth']}")
    if c["net_channels"] < 1 or c["clusters"] < 1:
        raise CheckpointError(f"{where}: config net_channels {c['net_channels']} and clusters "
                              f"{c['clusters']} must be positive")
    if c["iter_num"] < 0 or c["side_channels"] not in (0, 1, 2):
        raise CheckpointError(f"{where}: config iter_num {c['iter_num']} must be >= 0 and "
                              f"side_channels {c['side_channels']} 0, 1 or 2")
    if c["net_depth"] // (c["iter_num"] + 1) < 2:
        raise CheckpointError(f"{where}: config net_depth {c['net_depth']} / (iter_num "
                              f"{c['iter_num']} + 1) must be at least 2")
    return c


def _is_number(value):
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def expected_shape(name, config):
    """The PyTorch shape of tensor |name| in the model of |config| (None: not of this model)."""
    c, k = config["net_channels"], config["clusters"]
    m = re.fullmatch(r"weights_(init|iter\.\d+)\.(.+)\.(weight|bias|running_mean|running_var|"
                     r"num_batches_tracked)", name)
    if not m:
        return None
    stage, module, kind = m.groups()
    if kind == "num_batches_tracked":
        return ()
    inputs = 4 + config["side_channels"] + (0 if stage == "init" else 2)
    convs = {"conv1": (c, inputs), "output": (1, c), "down1.conv.3": (k, c), "up1.conv.3": (k, c)}
    norms = {"down1.conv.1": c, "up1.conv.1": c}
    for part in ("l1_1", "l1_2"):
        for i in range(config["net_depth"] // (config["iter_num"] + 1) // 2):
            w = 2 * c if part == "l1_2" and i == 0 else c  # l1_2.0 takes [l1_1, up1]
            p = f"{part}.{i}"
            convs.update({f"{p}.conv.3": (c, w), f"{p}.conv.7": (c, c)})
            norms.update({f"{p}.conv.1": w, f"{p}.conv.5": c})
            if w != c:
                convs[f"{p}.shot_cut"] = (c, w)
    for i in range(config["net_depth"] // (config["iter_num"] + 1) // 2):
        p = f"l2.{i}"
        convs.update({f"{p}.conv1.3": (c, c), f"{p}.conv2.2": (k, k), f"{p}.conv3.4": (c, c)})
        norms.update({f"{p}.conv1.1": c, f"{p}.conv2.0": k, f"{p}.conv3.2": c})
    if module in convs:
        out, inp = convs[module]
        return (out, inp, 1, 1) if kind == "weight" else (out,) if kind == "bias" else None
    if module in norms:
        return (norms[module],)
    return None


def check_state_dict(state, names, config, where):
    """|state| (name → array) holds exactly |names|, each of its shape, every value finite and
    every running_var non-negative."""
    import numpy as np
    missing = [n for n in names if n not in state]
    extra = [n for n in state if n not in set(names)]
    if missing or extra:
        raise CheckpointError(f"{where}: the state dict does not match config {config}: "
                              f"{len(missing)} missing (first {missing[:3]}), {len(extra)} extra "
                              f"(first {extra[:3]})")
    for name in names:
        array = np.asarray(state[name])
        shape = expected_shape(name, config)
        if shape is None or tuple(array.shape) != shape:
            raise CheckpointError(f"{where}: tensor '{name}' has shape {tuple(array.shape)}, "
                                  f"expected {shape} for config {config}")
        check_values(array, name, where, non_negative=name.endswith(".running_var"))


def check_values(array, name, where, non_negative=False):
    """Every value of |array| finite (and not negative for a variance)."""
    import numpy as np
    values = np.asarray(array, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise CheckpointError(f"{where}: tensor '{name}' element {bad[0]} is "
                              f"{values.flat[bad[0]]}, not finite")
    if non_negative:
        negative = np.flatnonzero(values < 0)
        if negative.size:
            raise CheckpointError(f"{where}: tensor '{name}' element {negative[0]} is "
                                  f"{values.flat[negative[0]]}, negative (it is a variance)")
