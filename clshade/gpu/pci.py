"""Which OpenCL device is a given NVIDIA GPU: matched by PCI address, never by list order.

A scheduler (Ray, Slurm, a user's CUDA_VISIBLE_DEVICES) names GPUs by CUDA index or UUID.
OpenCL lists its devices in an order of its own, so the two are matched by the PCI address
(domain, bus, device) that both sides report: NVML (libnvidia-ml, the NVIDIA driver's
management library) gives it for a CUDA index or UUID, and NVIDIA's OpenCL gives it for a
device through cl_nv_device_attribute_query (CL_DEVICE_PCI_DOMAIN_ID_NV, _BUS_ID_NV,
_SLOT_ID_NV) or cl_khr_pci_bus_info.

NVIDIA's OpenCL lists only the GPUs CUDA_VISIBLE_DEVICES names (seen on an H200 machine:
'0' lists the GPU, '1' none), and Ray sets that variable for each GPU worker, so a worker's
OpenCL sees its own GPU alone; the PCI match makes sure of it wherever the variable is not
set or a driver does otherwise.

``device_for_gpu`` returns the OpenCL device and, where the match cannot be made (no NVML,
no PCI attributes, no device at that address), a one-line note of what was used instead:
NVIDIA's GPU at that place in OpenCL's list, or clshade's usual device.
"""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass

from .device import DeviceEntry, enumerate_devices, is_gpu, pick_device

#: cl_nv_device_attribute_query's PCI attributes and cl_khr_pci_bus_info's
CL_DEVICE_PCI_BUS_ID_NV = 0x4008
CL_DEVICE_PCI_SLOT_ID_NV = 0x4009
CL_DEVICE_PCI_DOMAIN_ID_NV = 0x400A
CL_DEVICE_PCI_BUS_INFO_KHR = 0x410F


@dataclass(frozen=True)
class PciAddress:
    domain: int
    bus: int
    device: int

    def __str__(self) -> str:
        return f"{self.domain:08x}:{self.bus:02x}:{self.device:02x}"


def opencl_pci_address(device) -> PciAddress | None:
    """The PCI address an OpenCL device reports, or None where it reports none (NVIDIA's
    driver lists cl_khr_pci_bus_info but, through pyopencl, answers only the NV query)."""
    exts = device.extensions.split()
    if "cl_khr_pci_bus_info" in exts:
        try:
            raw = device.get_info(CL_DEVICE_PCI_BUS_INFO_KHR)
            if isinstance(raw, (bytes, bytearray)) and len(raw) >= 12:
                dom, bus, dev = (int.from_bytes(raw[i:i + 4], "little") for i in (0, 4, 8))
                return PciAddress(dom, bus, dev)
        except Exception:  # noqa: BLE001  (listed but not answered: try NVIDIA's own query)
            pass
    if "cl_nv_device_attribute_query" in exts:
        try:
            bus = int(device.get_info(CL_DEVICE_PCI_BUS_ID_NV))
            slot = int(device.get_info(CL_DEVICE_PCI_SLOT_ID_NV))
        except Exception:  # noqa: BLE001
            return None
        try:
            dom = int(device.get_info(CL_DEVICE_PCI_DOMAIN_ID_NV))
        except Exception:  # noqa: BLE001  (older drivers: no domain attribute)
            dom = 0
        return PciAddress(dom, bus, slot)
    return None


class _NvmlPciInfo(ctypes.Structure):  # nvmlPciInfo_t (nvml.h)
    _fields_ = [("busIdLegacy", ctypes.c_char * 16), ("domain", ctypes.c_uint),
                ("bus", ctypes.c_uint), ("device", ctypes.c_uint),
                ("pciDeviceId", ctypes.c_uint), ("pciSubSystemId", ctypes.c_uint),
                ("busId", ctypes.c_char * 32)]


def nvml_pci_address(gpu: str) -> PciAddress:
    """The PCI address NVML gives for a CUDA GPU id: an index ('0', in PCI order, which is
    CUDA's order on a machine of one GPU model or with CUDA_DEVICE_ORDER=PCI_BUS_ID) or a
    UUID ('GPU-...').  OSError where NVML cannot say."""
    try:
        nvml = ctypes.CDLL("libnvidia-ml.so.1")
    except OSError:
        raise OSError("no NVIDIA management library (libnvidia-ml.so.1)") from None
    if nvml.nvmlInit_v2() != 0:
        raise OSError("NVML did not start")
    try:
        handle = ctypes.c_void_p()
        if str(gpu).startswith(("GPU-", "MIG-")):
            rc = nvml.nvmlDeviceGetHandleByUUID(str(gpu).encode(), ctypes.byref(handle))
        else:
            rc = nvml.nvmlDeviceGetHandleByIndex_v2(ctypes.c_uint(int(gpu)),
                                                     ctypes.byref(handle))
        if rc != 0:
            raise OSError(f"NVML has no GPU {gpu} (error {rc})")
        info = _NvmlPciInfo()
        rc = nvml.nvmlDeviceGetPciInfo_v3(handle, ctypes.byref(info))
        if rc != 0:
            raise OSError(f"NVML gave no PCI address for GPU {gpu} (error {rc})")
        return PciAddress(info.domain, info.bus, info.device)
    finally:
        nvml.nvmlShutdown()


def match_gpu(gpu: str, visible: list[str], address: PciAddress | None,
              entries: list[DeviceEntry], addresses: list[PciAddress | None],
              reason: str = "") -> tuple[DeviceEntry | None, str | None]:
    """The OpenCL device at ``address`` (GPU ``gpu``'s PCI address; None where unknown, and
    ``reason`` says why) among ``entries`` (at ``addresses``): (entry, None).  Else the GPU
    by list order, with a note saying so: its place among the ``visible`` GPUs where OpenCL
    lists that many (NVIDIA's lists only those CUDA_VISIBLE_DEVICES names), else its
    index; else (None, note)."""
    if address is not None:
        for e, a in zip(entries, addresses, strict=True):
            if a == address:
                return e, None
        reason = f"no OpenCL device is at PCI {address}"
    gpus = [e for e in entries if is_gpu(e.device)
            and "nvidia" in e.platform.name.lower()]  # (a CUDA id names an NVIDIA GPU)
    if gpu in visible and len(gpus) == len(visible):
        position = visible.index(gpu)
    else:
        position = int(gpu) if str(gpu).isdigit() else len(gpus)
    if position < len(gpus):
        e = gpus[position]
        return e, (f"GPU {gpu}: {reason}; using OpenCL's GPU {position} by list order "
                   f"({e.label})")
    return None, f"GPU {gpu}: {reason}, and OpenCL lists {len(gpus)} NVIDIA GPUs"


def device_for_gpu(gpu: str, fallback: str | None = None) -> tuple[DeviceEntry, str | None]:
    """The OpenCL device of CUDA GPU ``gpu`` (a scheduler's id for it) and a note where it
    was not found by PCI address (then the GPU by list order, else ``fallback``'s device,
    as pick_device chooses it)."""
    entries = enumerate_devices()
    try:
        address, reason = nvml_pci_address(gpu), ""
    except (OSError, ValueError) as exc:
        address, reason = None, f"cannot read its PCI address ({exc})"
    entry, note = match_gpu(str(gpu), visible_gpus(), address, entries,
                            [opencl_pci_address(e.device) for e in entries], reason)
    if entry is None:
        entry = pick_device(fallback)
        note = f"{note}; using {entry.label}"
    return entry, note


def visible_gpus() -> list[str]:
    """The GPU ids CUDA_VISIBLE_DEVICES gives this process (empty where it is unset)."""
    value = os.environ.get("CUDA_VISIBLE_DEVICES", "").strip()
    return [v.strip() for v in value.split(",") if v.strip()] if value else []
