#!/usr/bin/env python3
"""Convert an official OANet PyTorch checkpoint into an oanet-vk HDF5 checkpoint.

Input: model_best.pth or checkpoint.pth as the published train.py saves them, a dict with
'state_dict', 'epoch' (= steps done), 'best_acc' and 'optimizer' (torch.optim.Adam's
state_dict); a bare state dict is accepted too. A 'module.' prefix (nn.DataParallel) is removed.
The model configuration is inferred from the tensor shapes.

Output layout (read by host/core/checkpoint.h): every tensor under /state_dict/<name> with its
PyTorch shape, /config attributes, the Adam moments under /optimizer/exp_avg(_sq)/<name> with
attribute step, global_step = epoch, and best_acc under /metadata/numbers.

Needs torch and h5py (Debian: python3-torch python3-h5py). They are optional for the project:
the C++ build never uses this script, and without torch it cannot run (only --help works).
"""
import argparse
import os
import pickle
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from export_pytorch_checkpoint import model_names  # noqa: E402  the layout, in one place
from pytorch_checkpoint_checks import (CheckpointError, check_config, check_state_dict,  # noqa
                                       check_values, run_checked, write_atomically)

BUFFER_SUFFIXES = (".running_mean", ".running_var", ".num_batches_tracked")

# The globals a checkpoint of the published train.py names besides plain data: the rebuild
# functions of tensors, OrderedDict (state dicts), torch.Size, and (legacy, pre-1.6 files) the
# storage classes. torch.load resolves the storages of a zip file itself.
ALLOWED_GLOBALS = {("collections", "OrderedDict"), ("torch._utils", "_rebuild_tensor_v2"),
                   ("torch._utils", "_rebuild_parameter"), ("torch", "Size")}


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pth", help="PyTorch checkpoint (model_best.pth, checkpoint.pth)")
    parser.add_argument("output", help="HDF5 checkpoint to write (replaced atomically)")
    parser.add_argument("--use_fundamental", action="store_true",
                        help="a fundamental-mode model (e.g. the GL3D sift-4000 one), recorded "
                             "as /config use_fundamental 1; the shapes cannot tell")
    return parser.parse_args()


def infer_config(state, where):
    """ModelConfig fields from the state dict's names and shapes."""
    for name in ("weights_init.conv1.weight", "weights_init.down1.conv.3.weight"):
        if name not in state or len(getattr(state[name], "shape", ())) != 4:
            raise CheckpointError(f"{where} holds no OANet state dict ('{name}' is missing or "
                                  f"not a 4-D tensor)")
    conv1 = state["weights_init.conv1.weight"]
    def indices(pattern):
        return {int(m.group(1)) for m in (re.match(pattern, k) for k in state) if m}

    iterations = indices(r"weights_iter\.(\d+)\.")
    blocks = indices(r"weights_init\.l1_1\.(\d+)\.")
    iter_num = len(iterations)
    return {
        "net_channels": int(conv1.shape[0]),
        "side_channels": int(conv1.shape[1]) - 4,
        "clusters": int(state["weights_init.down1.conv.3.weight"].shape[0]),
        "iter_num": iter_num,
        "net_depth": 2 * len(blocks) * (iter_num + 1),
    }


def adam_moments(checkpoint, parameter_names, where):
    """(step, {name: exp_avg}, {name: exp_avg_sq}) from torch.optim.Adam's state_dict."""
    optimizer = checkpoint.get("optimizer")
    if not optimizer or not optimizer.get("state"):
        return 0, {}, {}
    ids = [i for group in optimizer["param_groups"] for i in group["params"]]
    if len(ids) != len(parameter_names):
        raise CheckpointError(f"{where}: the optimizer has {len(ids)} parameters but the state "
                              f"dict {len(parameter_names)}")
    steps, exp_avg, exp_avg_sq = set(), {}, {}
    # The optimizer's parameter order is model.parameters(), which is the state dict's order
    # without the buffers.
    for index, name in zip(ids, parameter_names):
        entry = optimizer["state"].get(index)
        if entry is None:
            raise CheckpointError(f"{where}: the optimizer state has no entry for parameter "
                                  f"{name}; it is incomplete")
        steps.add(int(float(entry["step"])))
        exp_avg[name] = entry["exp_avg"]
        exp_avg_sq[name] = entry["exp_avg_sq"]
        check_values(exp_avg[name].detach().cpu().numpy(), "exp_avg of " + name, where)
        check_values(exp_avg_sq[name].detach().cpu().numpy(), "exp_avg_sq of " + name, where,
                     non_negative=True)
    if len(steps) != 1 or min(steps) < 0:
        raise CheckpointError(f"{where}: parameters have Adam steps {sorted(steps)}; expected "
                              f"one non-negative step")
    return steps.pop(), exp_avg, exp_avg_sq


def write_tensor(group, name, tensor, np):
    array = tensor.detach().cpu().numpy()
    if name.endswith(".num_batches_tracked"):
        group.create_dataset(name, data=np.int64(array))
    else:
        group.create_dataset(name, data=array.astype(np.float32))


def main():
    args = parse_args()
    try:
        import h5py
        import numpy as np
        import torch
    except ImportError as error:
        sys.exit(f"{error}: this tool needs torch and h5py (Debian: python3-torch python3-h5py)")

    checkpoint = load_restricted(torch, args.pth)
    wrapped = isinstance(checkpoint, dict) and "state_dict" in checkpoint
    state = checkpoint["state_dict"] if wrapped else checkpoint
    if not isinstance(state, dict) or not all(isinstance(k, str) for k in state):
        raise CheckpointError(f"{args.pth} holds a {type(state).__name__}, not a state dict")
    state = {k[len("module."):] if k.startswith("module.") else k: v for k, v in state.items()}
    if not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise CheckpointError(f"{args.pth}: the state dict holds values that are not tensors")
    config = check_config(infer_config(state, args.pth), args.pth)
    config["use_fundamental"] = int(args.use_fundamental)
    parameter_names = [k for k in state if not k.endswith(BUFFER_SUFFIXES)]
    missing_counts = [k[: -len(".running_mean")] + ".num_batches_tracked"
                      for k in state if k.endswith(".running_mean")]
    epoch = checkpoint.get("epoch", 0) if wrapped else 0
    if not isinstance(epoch, int) or epoch < 0:
        raise CheckpointError(f"{args.pth}: 'epoch' is {epoch!r}, not a step count")
    arrays = {k: v.detach().cpu().numpy() for k, v in state.items()}
    for name in missing_counts:  # checkpoints older than PyTorch 0.4.1 lack them
        arrays.setdefault(name, np.int64(epoch))
    check_state_dict(arrays, [name for name, _ in model_names(config)], config, args.pth)
    step, exp_avg, exp_avg_sq = adam_moments(checkpoint if wrapped else {}, parameter_names,
                                             args.pth)

    def write(tmp):
        with h5py.File(tmp, "w") as out:
            write_checkpoint(out, np, config, state, missing_counts, epoch, step, exp_avg,
                             exp_avg_sq, checkpoint if wrapped else {}, args.pth)

    write_atomically(args.output, write)
    print(f"{args.output}: {len(state)} tensors, config {config}, global_step {epoch}, "
          f"Adam step {step}{'' if exp_avg else ' (no optimizer state)'}")


class RestrictedUnpickler(pickle.Unpickler):
    """Resolves ALLOWED_GLOBALS only: a .pth is a pickle, and a full unpickle runs whatever
    callable it names (a crafted file ran a shell command). |storage(key, dtype)| gives the
    tensor storage the zip archive holds under |key|."""

    def __init__(self, file, storage):
        super().__init__(file)
        self.storage = storage

    def find_class(self, module, name):
        if (module, name) in ALLOWED_GLOBALS or (module == "torch" and name.endswith("Storage")):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"global '{module}.{name}' is not allowed")

    def persistent_load(self, pid):
        # torch.save's zip format: ('storage', storage class, key, location, element count).
        if not (isinstance(pid, tuple) and len(pid) == 5 and pid[0] == "storage"):
            raise pickle.UnpicklingError(f"unknown persistent id {pid!r}")
        return self.storage(str(pid[2]), pid[1].dtype)


def load_restricted(torch, path):
    """The checkpoint at |path|, tensors and plain containers only. torch.save's zip format
    (torch >= 1.6) is unpickled here by RestrictedUnpickler: torch.load(weights_only=True) of
    torch 1.13 (Debian 12) refuses the floats every checkpoint holds ('Unsupported operand 71',
    BINFLOAT), and it ignores a pickle_module. The legacy format goes to weights_only=True."""
    import io
    import zipfile
    try:
        if not zipfile.is_zipfile(path):
            return torch.load(path, map_location="cpu", weights_only=True)
        with zipfile.ZipFile(path) as archive:
            pickles = [n for n in archive.namelist() if n.rsplit("/", 1)[-1] == "data.pkl"]
            if len(pickles) != 1:
                raise CheckpointError(f"{path}: a zip archive without one data.pkl: not a "
                                      f"torch.save checkpoint")
            folder = pickles[0][: -len("data.pkl")]

            storages = {}  # tensors that are views of one storage share it

            def storage(key, dtype):
                if key not in storages:
                    raw = bytearray(archive.read(f"{folder}data/{key}"))
                    storages[key] = (torch.frombuffer(raw, dtype=dtype) if raw else
                                     torch.tensor([], dtype=dtype)).storage()
                return storages[key]

            return RestrictedUnpickler(io.BytesIO(archive.read(pickles[0])), storage).load()
    except TypeError as error:  # torch < 1.13 has no weights_only
        raise CheckpointError(f"{path}: this torch {torch.__version__} cannot load a legacy-format "
                              f"checkpoint safely ({error}); upgrade to torch 1.13 or later, or "
                              f"save it again with torch >= 1.6") from None
    except pickle.UnpicklingError as error:
        raise CheckpointError(f"{path}: refused: it holds objects other than tensors and plain "
                              f"data, which loading would run as code "
                              f"({str(error).splitlines()[0]})") from None
    except (EOFError, RuntimeError, ValueError, KeyError, zipfile.BadZipFile) as error:
        raise CheckpointError(f"{path}: not a PyTorch checkpoint (empty, truncated or another "
                              f"format: {error})") from None


def write_checkpoint(out, np, config, state, missing_counts, epoch, step, exp_avg, exp_avg_sq,
                     checkpoint, source):
    """The oanet-vk layout into the open h5py file |out|; |checkpoint| is the wrapping dict ({}
    for a bare state dict)."""
    out.attrs["format"] = "oanet-vk checkpoint"
    out.attrs["format_version"] = np.int64(1)
    out.attrs["global_step"] = np.int64(epoch)
    group = out.create_group("config")
    for key, value in config.items():
        group.attrs[key] = np.int64(value)
    state_group = out.create_group("state_dict")
    for name, tensor in state.items():
        write_tensor(state_group, name, tensor, np)
    for name in missing_counts:  # checkpoints older than PyTorch 0.4.1 lack them
        if name not in state:
            state_group.create_dataset(name, data=np.int64(epoch))
    optimizer = out.create_group("optimizer")
    optimizer.attrs["step"] = np.int64(step)
    for group_name, moments in (("exp_avg", exp_avg), ("exp_avg_sq", exp_avg_sq)):
        if moments:
            moment_group = optimizer.create_group(group_name)
            for name, tensor in moments.items():
                write_tensor(moment_group, name, tensor, np)
    numbers = out.create_group("metadata/numbers")
    if "best_acc" in checkpoint:
        numbers.attrs["best_acc"] = np.float64(float(checkpoint["best_acc"]))
    out.create_group("metadata/text").attrs["source"] = os.path.basename(source)
    out.flush()


if __name__ == "__main__":
    run_checked(main, "import_pytorch_checkpoint.py")
