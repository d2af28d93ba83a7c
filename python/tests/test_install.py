"""cmake --install puts the module under the prefix (python/CMakeLists.txt's
OANET_PYTHON_INSTALL_DIR), where it imports and runs with liboanet_vk.so from <prefix>/lib."""
import os
import subprocess
import sys

from conftest import tool


def test_the_installed_module_imports_and_runs(tmp_path):
    prefix = tmp_path / "prefix"
    done = subprocess.run([tool("OANET_CMAKE_COMMAND"), "--install", tool("OANET_BUILD_DIR"),
                           "--prefix", prefix], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    modules = list(prefix.glob("lib/python3*/*-packages/oanet_vk*.so"))
    assert len(modules) == 1, list(prefix.rglob("*"))
    code = ("import numpy as np, oanet_vk; print(oanet_vk.__file__)\n"
            "m = oanet_vk.Matcher(device='cpu')\n"
            "xy = np.random.default_rng(0).uniform(0, 200, (30, 4)).astype(np.float32)\n"
            "r = m.filter(xy, (200, 200, 100, 80), (200, 200, 100, 80), np.full((30, 2), .5))\n"
            "print(len(r.logits))\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(modules[0].parent)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    path, count = done.stdout.split()
    assert path == str(modules[0]) and count == "30"
