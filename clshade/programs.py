"""Locating, building and caching the OpenCL programs in kernels/.

Sources are assembled by inlining their ``#include "..."`` files (each once), with #line
directives so the compiler's messages name the real file and line; a failed build raises
KernelBuildError with the first error as ``file:line: message``.  Built programs are cached
per context by (file, defines); PoCL also keeps its own on-disk cache of compiled binaries.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

from .errors import KernelBuildError
from .paths import kernel_dir

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')


def assemble(name: str, extra: str = "") -> str:
    """The source of kernels/``name`` with its includes inlined."""
    root = kernel_dir()
    seen: set[Path] = set()

    def expand(path: Path) -> list[str]:
        if path in seen:
            return []
        seen.add(path)
        if not path.is_file():
            raise KernelBuildError(f"kernel source not found: {path}")
        out = [f'#line 1 "{path}"']
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = _INCLUDE.match(line)
            if m:
                out += expand(path.parent / m.group(1))
                out.append(f'#line {n + 1} "{path}"')
            else:
                out.append(line)
        return out

    return extra + "\n".join(expand(root / name)) + "\n"


_ERROR = re.compile(r"^(?P<file>[^\s:][^:]*):(?P<line>\d+):(?:\d+:)?\s*error:\s*(?P<msg>.*)$",
                    re.M)


def _first_error(log: str) -> str:
    m = _ERROR.search(log)
    if m:
        return f"{m.group('file')}:{m.group('line')}: error: {m.group('msg').strip()}"
    lines = [ln for ln in log.splitlines() if ln.strip()]
    return lines[0] if lines else "unknown build error"


def define_flags(defines: dict | None) -> list[str]:
    return [f"-D{k}={v}" for k, v in sorted((defines or {}).items())]


def build(ctx, name: str, defines: dict | None = None, extra_source: str = ""):
    """Build kernels/``name`` for every device of ``ctx`` with ``-D`` ``defines``."""
    import pyopencl as cl

    src = assemble(name, extra_source)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return cl.Program(ctx, src).build(options=define_flags(defines))
    except cl.RuntimeError as exc:
        log = str(exc)
        raise KernelBuildError(f"building {name} failed: {_first_error(log)}") from None


class ProgramCache:
    """Programs of one context, built once per (file, defines)."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self._programs: dict = {}

    def get(self, name: str, defines: dict | None = None):
        key = (name, tuple(sorted((defines or {}).items())))
        if key not in self._programs:
            self._programs[key] = build(self.ctx, name, defines)
        return self._programs[key]

    def __len__(self) -> int:
        return len(self._programs)
