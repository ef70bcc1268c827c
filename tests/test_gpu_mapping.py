"""Which OpenCL device a scheduler's GPU id opens (clshade.gpu.pci): by PCI address whatever
the two lists' orders, by list order with a note where no address can be had, and the
usual device with a note where there is no such GPU."""

from types import SimpleNamespace

import pyopencl as cl
import pytest

from clshade.gpu.device import DeviceEntry
from clshade.gpu.pci import PciAddress, device_for_gpu, match_gpu, opencl_pci_address


def _entry(i, name, gpu=True, platform="NVIDIA CUDA"):
    dev = SimpleNamespace(name=name, type=cl.device_type.GPU if gpu else cl.device_type.CPU)
    return DeviceEntry(i, 0 if gpu else 1, i, SimpleNamespace(name=platform), dev)


ENTRIES = [_entry(0, "card at 0x41"), _entry(1, "card at 0x3b"), _entry(2, "card at 0x86"),
           _entry(3, "cpu", gpu=False, platform="Portable Computing Language")]
ADDRS = [PciAddress(0, 0x41, 0), PciAddress(0, 0x3B, 0), PciAddress(0, 0x86, 0), None]


@pytest.mark.parametrize("bus,want", [(0x3B, 1), (0x41, 0), (0x86, 2)])
def test_by_pci_address_whatever_the_order(bus, want):
    e, note = match_gpu("1", [], PciAddress(0, bus, 0), ENTRIES, ADDRS)
    assert e is ENTRIES[want] and note is None


def test_domain_and_device_count():
    e, note = match_gpu("0", [], PciAddress(1, 0x41, 0), ENTRIES, ADDRS)
    assert "no OpenCL device is at PCI 00000001:41:00" in note
    assert e is ENTRIES[0] and "by list order" in note


def test_by_list_order_where_no_address():
    # no CUDA_VISIBLE_DEVICES: the id is the GPU's index
    e, note = match_gpu("2", [], None, ENTRIES, [None] * 4, "cannot read its PCI address (x)")
    assert e is ENTRIES[2]
    assert note == ("GPU 2: cannot read its PCI address (x); using OpenCL's GPU 2 by list "
                    "order (NVIDIA CUDA | card at 0x86)")
    # CUDA_VISIBLE_DEVICES=5,7 and OpenCL lists just those two: its place among them
    two = ENTRIES[:2]
    e, note = match_gpu("7", ["5", "7"], None, two, [None, None], "r")
    assert e is two[1] and "GPU 1 by list order" in note


def test_no_such_gpu():
    e, note = match_gpu("9", [], None, ENTRIES, [None] * 4, "r")
    assert e is None and note == "GPU 9: r, and OpenCL lists 3 NVIDIA GPUs"
    # a CPU (or a simulator calling itself a GPU) is never taken for a CUDA id
    e, note = match_gpu("0", [], None, [_entry(0, "sim", platform="Oclgrind"), ENTRIES[3]],
                        [None, None], "r")
    assert e is None


def test_this_machines_devices():
    """On any machine: every device's PCI query answers (an address or None), and a GPU id
    always gives a device, found by address on an NVIDIA machine, else with a note."""
    import pyopencl

    for p in pyopencl.get_platforms():
        for d in p.get_devices():
            a = opencl_pci_address(d)
            assert a is None or isinstance(a, PciAddress)
    entry, note = device_for_gpu("0")
    assert entry is not None
    if note is not None:
        assert note.startswith("GPU 0: ")
