"""Choosing an OpenCL device, and describing the ones there are.

The default is PoCL's CPU device; ``--device`` or the CLSHADE_DEVICE environment variable picks
another by index (``1``, or ``platform:device`` such as ``0:1``) or by a case-insensitive part
of its platform or device name (``nvidia``, ``pthread``).  Without either, pyopencl's own
PYOPENCL_CTX (``platform:device`` indices, or ``platform`` alone) is honoured.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from ..errors import DeviceError

ENV_VAR = "CLSHADE_DEVICE"
PYOPENCL_VAR = "PYOPENCL_CTX"
INSTALL_HINT = ("install an OpenCL driver: Debian/Ubuntu 'apt install pocl-opencl-icd', "
                "or 'pip install pocl-binary-distribution'")


@dataclass(frozen=True)
class DeviceEntry:
    index: int
    platform_index: int
    device_index: int
    platform: object
    device: object

    @property
    def label(self) -> str:
        return f"{self.platform.name.strip()} | {self.device.name.strip()}"


def enumerate_devices() -> list[DeviceEntry]:
    import pyopencl as cl

    try:
        platforms = cl.get_platforms()
    except cl.Error as exc:
        raise DeviceError(f"no OpenCL platform found ({exc}); {INSTALL_HINT}") from None
    out = []
    for pi, p in enumerate(platforms):
        try:
            devs = p.get_devices()
        except cl.Error:
            continue
        for di, d in enumerate(devs):
            out.append(DeviceEntry(len(out), pi, di, p, d))
    if not out:
        raise DeviceError(f"no OpenCL device found; {INSTALL_HINT}")
    return out


def is_gpu(device) -> bool:
    """Whether a pyopencl Device is a GPU."""
    import pyopencl as cl

    return bool(device.type & cl.device_type.GPU)


def _default(entries: list[DeviceEntry]) -> DeviceEntry:
    import pyopencl as cl

    def is_cpu(e):
        return bool(e.device.type & cl.device_type.CPU)

    for test in (lambda e: is_cpu(e) and "portable computing" in e.platform.name.lower(),
                 is_cpu, lambda e: True):
        for e in entries:
            if test(e):
                return e
    raise AssertionError("unreachable")


def pick_device(spec: str | int | None = None) -> DeviceEntry:
    """The device ``spec`` names (see the module doc), or the default."""
    entries = enumerate_devices()
    if spec is None:
        spec = os.environ.get(ENV_VAR) or None
    if spec is None and os.environ.get(PYOPENCL_VAR, "").strip():
        return _pyopencl_ctx(entries, os.environ[PYOPENCL_VAR].strip())
    if spec is None:
        return _default(entries)
    s = str(spec).strip()
    if s.isdigit():
        i = int(s)
        if i < len(entries):
            return entries[i]
        raise DeviceError(f"device {s}: there are only {len(entries)} devices "
                          "(see 'clshade info')")
    if ":" in s and all(part.isdigit() for part in s.split(":", 1)):
        pi, di = (int(x) for x in s.split(":", 1))
        for e in entries:
            if (e.platform_index, e.device_index) == (pi, di):
                return e
        raise DeviceError(f"device {s}: no device {di} on platform {pi} (see 'clshade info')")
    for e in entries:
        if s.lower() in e.label.lower():
            return e
    raise DeviceError(f"device {s!r}: no OpenCL device matches (see 'clshade info')")


def _pyopencl_ctx(entries: list[DeviceEntry], value: str) -> DeviceEntry:
    """The device pyopencl's PYOPENCL_CTX names: 'P:D', 'P' (its first device) or 'P:'."""
    pi, _, di = value.partition(":")
    if pi.isdigit() and (di.isdigit() or not di):
        for e in entries:
            if e.platform_index == int(pi) and e.device_index == int(di or 0):
                return e
    raise DeviceError(f"${PYOPENCL_VAR}={value!r}: no such OpenCL platform:device "
                      "(see 'clshade info')")


def describe(spec: str | None = None) -> str:
    """What ``clshade info`` prints: every device, what matters about it, and the choice
    (or, where ``spec`` or the environment names no device, why not: the list is still
    printed)."""
    import pyopencl as cl

    entries = enumerate_devices()
    try:
        chosen = pick_device(spec)
    except DeviceError as exc:
        chosen, problem = None, str(exc)
    lines = []
    last_platform = None
    for e in entries:
        if e.platform_index != last_platform:
            p = e.platform
            lines.append(f"platform {e.platform_index}: {p.name.strip()} ({p.version.strip()})")
            last_platform = e.platform_index
        d = e.device
        mark = "  <- clshade uses this" if chosen and e.index == chosen.index else ""
        lines.append(f"  device {e.index} ({e.platform_index}:{e.device_index}): "
                     f"{d.name.strip()} [{cl.device_type.to_string(d.type)}]{mark}")
        fp64 = "yes" if d.double_fp_config else "no"
        lines.append(f"    compute units {d.max_compute_units}, max work-group "
                     f"{d.max_work_group_size}, vector width float "
                     f"{d.preferred_vector_width_float} / int {d.preferred_vector_width_int}")
        lines.append(f"    global memory {d.global_mem_size / 2**30:.1f} GiB, max allocation "
                     f"{d.max_mem_alloc_size / 2**30:.1f} GiB, local memory "
                     f"{d.local_mem_size // 1024} KiB, fp64 {fp64}")
        lines.append(f"    {d.version.strip()}, driver {d.driver_version.strip()}")
    if chosen is None:
        lines.append(f"clshade cannot choose: {problem}")
        return "\n".join(lines)
    src = ("--device" if spec else f"${ENV_VAR}" if os.environ.get(ENV_VAR)
           else f"${PYOPENCL_VAR}" if os.environ.get(PYOPENCL_VAR, "").strip() else "default")
    lines.append(f"clshade uses device {chosen.index}: {chosen.label} ({src})")
    return "\n".join(lines)
