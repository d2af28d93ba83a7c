"""oanet_vk.devices() is `oanet devices --json`'s device list, each marked selected or not."""
import json
import subprocess

import pytest

import oanet_vk
from conftest import tool


@pytest.mark.vulkan
def test_devices_are_those_of_oanet_devices_json():
    done = subprocess.run([tool("OANET_CLI"), "devices", "--json"], capture_output=True,
                          text=True)
    try:
        devices = oanet_vk.devices()
    except oanet_vk.DeviceError:
        assert done.returncode == 4, done.stdout + done.stderr  # the command: no device either
        pytest.skip("no usable Vulkan device")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert [d.pop("selected") for d in devices] == [
        d["index"] == report["selected"] for d in report["devices"]]
    assert devices == report["devices"]
    assert all(isinstance(d["name"], str) and d["heaps"] for d in devices)
