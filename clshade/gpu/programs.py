"""Locating, building and caching the OpenCL programs in kernels/.

Sources are assembled by inlining their ``#include "..."`` files (each once), with #line
directives so the compiler's messages name the real file and line; a failed build raises
KernelBuildError with the first error as ``file:line: message``.  Built programs are cached
per context by (file, defines); PoCL also keeps its own on-disk cache of compiled binaries.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import warnings
from pathlib import Path

from ..errors import KernelBuildError
from ..paths import kernel_dir

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$')


_INSERT = re.compile(r"^\s*/\*\s*@user:\s*(\w+)\s*\*/\s*$")


def assemble(name: str | Path, extra: str = "", inserts: dict | None = None) -> str:
    """The source of kernels/``name`` (or of the file at path ``name``), includes inlined.

    An include is looked up beside the including file, then in kernels/.  A line
    ``/* @user: NAME */`` is replaced by the file ``inserts[NAME]`` (a user's shader), with
    #line directives so the compiler's messages name that file and line.
    """
    return assemble_mapped(name, extra, inserts)[0]


def assemble_mapped(name: str | Path, extra: str = "", inserts: dict | None = None
                    ) -> tuple[str, list]:
    """assemble(), and for each line of the result the (file, line) it came from (None for
    directives), for compilers that ignore #line (NVIDIA's reports "<kernel>:LINE")."""
    root = kernel_dir()
    seen: set[Path] = set()

    def expand(path: Path) -> list[tuple[str, tuple | None]]:
        if path in seen:
            return []
        seen.add(path)
        if not path.is_file():
            raise KernelBuildError(f"kernel source not found: {path}")
        out = [(f'#line 1 "{path}"', None)]
        for n, line in enumerate(path.read_text().splitlines(), 1):
            u = _INSERT.match(line)
            if u and inserts and u.group(1) in inserts:
                out += expand(Path(inserts[u.group(1)]).resolve())
                out.append((f'#line {n + 1} "{path}"', None))
                continue
            m = _INCLUDE.match(line)
            if m:
                inc = path.parent / m.group(1)
                out += expand(inc if inc.is_file() else root / m.group(1))
                out.append((f'#line {n + 1} "{path}"', None))
            else:
                out.append((line, (str(path), n)))
        return out

    path = Path(name)
    lines = expand(path if path.is_absolute() else root / path)
    origin = [None] * extra.count("\n") + [o for _, o in lines]
    return extra + "\n".join(text for text, _ in lines) + "\n", origin


# clang writes "file:line:col: error: msg"; PoCL's log "error: file:line:col: msg"
_ERRORS = (
    re.compile(r"^(?P<file>[^\s:][^:]*):(?P<line>\d+):(?:\d+:)?\s*error:\s*(?P<msg>.*)$", re.M),
    re.compile(r"^error:\s*(?P<file>[^\s:][^:]*):(?P<line>\d+):(?:\d+:)?\s*(?P<msg>.*)$", re.M),
)


def first_error(log: str, origin: list | None = None) -> str:
    hits = [m for rx in _ERRORS for m in [rx.search(log)] if m]
    if hits:
        m = min(hits, key=lambda h: h.start())
        file, line = m.group("file"), int(m.group("line"))
        if file.startswith("<") and origin and 0 < line <= len(origin) and origin[line - 1]:
            file, line = origin[line - 1]  # "<kernel>": the compiler ignored #line
        return f"{file}:{line}: error: {m.group('msg').strip()}"
    lines = [ln for ln in log.splitlines() if ln.strip()]
    return lines[0] if lines else "unknown build error"


def define_flags(defines: dict | None) -> list[str]:
    """-D flags for ``defines``, then any options in $CLSHADE_CL_OPTIONS (e.g.
    -cl-opt-disable, which the Oclgrind checks use)."""
    extra = os.environ.get("CLSHADE_CL_OPTIONS", "").split()
    return [f"-D{k}={v}" for k, v in sorted((defines or {}).items())] + extra


def build(ctx, name: str | Path, defines: dict | None = None, extra_source: str = "",
          inserts: dict | None = None):
    """Build kernels/``name`` for every device of ``ctx`` with ``-D`` ``defines`` (and the
    user files ``inserts`` at their markers)."""
    import pyopencl as cl

    src, origin = assemble_mapped(name, extra_source, inserts)
    if any(d.platform.name == "Oclgrind" for d in ctx.devices):
        # Oclgrind has no LLVM intrinsics for sqrt, floor, fmax...: the builtins (clshade.h)
        # and no racing read before raster_small.cl's atomics (a data race to its checker);
        # nothing forced inline (it cannot run the noalias scopes LLVM then adds)
        defines = {"CLSHADE_LIBRARY_MATH": 1, "SMALL_READ_FIRST": 0,
                   "CLSHADE_FORCED_INLINE": 0, **(defines or {})}
    program = cl.Program(ctx, src)
    try:
        with warnings.catch_warnings(), _quiet_stderr():
            warnings.simplefilter("ignore")
            return program.build(options=define_flags(defines))
    except cl.RuntimeError as exc:
        log = str(exc)
        raise KernelBuildError(f"building {name} failed: {first_error(log, origin)}") from None


@contextlib.contextmanager
def _quiet_stderr():
    """Keep the OpenCL compiler's own diagnostics (written straight to file descriptor 2)
    off the terminal: the build error is reported once, as an exception."""
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):
        yield
        return
    sys.stderr.flush()
    saved = os.dup(fd)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), fd)
        try:
            yield
        finally:
            os.dup2(saved, fd)
            os.close(saved)


def fingerprint(inserts: dict | None) -> tuple:
    """Inserted files by path and content, so an edited shader is rebuilt."""
    import hashlib

    out = []
    for k, path in sorted((inserts or {}).items()):
        try:
            digest = hashlib.sha1(Path(path).read_bytes()).hexdigest()
        except OSError:
            digest = "missing"
        out.append((k, str(path), digest))
    return tuple(out)


class ProgramCache:
    """Programs of one context, built once per (file, defines)."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self._programs: dict = {}

    def get(self, name: str, defines: dict | None = None, inserts: dict | None = None):
        key = (name, tuple(sorted((defines or {}).items())), fingerprint(inserts))
        if key not in self._programs:
            self._programs[key] = build(self.ctx, name, defines, inserts=inserts)
        return self._programs[key]

    def __len__(self) -> int:
        return len(self._programs)


# OpenCL C scalar types of kernel arguments -> numpy dtypes (vector types by name, below)
_SCALARS = {"char": "int8", "uchar": "uint8", "short": "int16", "ushort": "uint16",
            "int": "int32", "uint": "uint32", "long": "int64", "ulong": "uint64",
            "float": "float32", "double": "float64"}
_SIGNATURE = re.compile(r"__kernel\s+(?:__attribute__\(\(.*?\)\)\s+)?void\s+(\w+)\s*\(([^)]*)\)",
                        re.S)


def scalar_arg_dtypes(source: str, entry: str) -> list | None:
    """For pyopencl's Kernel.set_scalar_arg_dtypes: per argument of ``entry`` in ``source``,
    None for a pointer, else the numpy dtype of its by-value type (None overall if a type is
    not known).  With them set a launch packs its scalars directly: about 5 us on a CPU
    instead of 50-100 us for numpy scalars passed without them."""
    import numpy as np
    import pyopencl.cltypes as ct

    for name, params in _SIGNATURE.findall(source):
        if name != entry:
            continue
        out = []
        for p in params.split(","):
            p = re.sub(r"/\*.*?\*/", " ", p, flags=re.S).strip()
            if not p:
                continue
            if "*" in p or re.search(r"\b__(?:global|local|constant)\b|\bimage\w*_t\b", p):
                out.append(None)
                continue
            words = [w for w in re.findall(r"\w+", p) if w not in ("const", "__private")]
            t = words[0] if len(words) >= 2 else ""
            if t in _SCALARS:
                out.append(np.dtype(_SCALARS[t]))
            elif hasattr(ct, t):  # float4, int2, ...
                out.append(getattr(ct, t))
            else:
                return None
        return out
    return None
