"""The pass: one step of a frame, declaring the buffers it reads and writes.

A frame's plan is a list of passes in the order they run.  ``cull`` drops the passes whose
writes nobody reads (Filament's frame graph does the same), so a frame simulates only what
its outputs call for; ``--explain``, ``Renderer.plan()`` and the executor all use the one
list.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(eq=False)
class Pass:
    """One step of a frame: its name, the kernel file(s) and entry points it launches, how
    the scene specialised it (``detail`` in words, ``defines`` for the compiler), the
    frame resources (frame/resources.py) it reads and writes, and its time once run."""

    name: str
    kernel: str
    entry: tuple[str, ...]
    detail: str = ""
    defines: dict = field(default_factory=dict)
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    #: constants the pass stages for upload before the frame's first kernel
    uploads: tuple[str, ...] = ()
    #: entry points it may launch besides ``entry`` (prefix sums, capped variants)
    variants: tuple[str, ...] = ()
    light: int = -1  # shadow passes: the light's index among the lights that emit

    #: whether the pass can be encoded for a band of output rows at a time (fc.band): its
    #: kernels compute each row from inputs the passes before it completed
    banded = False

    def __post_init__(self) -> None:
        self.declared = frozenset(self.reads + self.writes + self.uploads)
        self._ms = 0.0
        self._timer: Callable[[], None] | None = None

    @property
    def ms(self) -> float:
        """The pass's time in the frame that last ran it: its kernels' device time (read
        from their profiling events when first asked, not on the frame's critical path)
        plus its host time."""
        if self._timer is not None:
            self._timer()
        return self._ms

    @ms.setter
    def ms(self, value: float) -> None:
        self._timer = None
        self._ms = float(value)

    def time_later(self, timer: Callable[[], None]) -> None:
        """Have ``timer()`` set ms (and the other passes' of its frame) when it is asked."""
        self._timer = timer

    def prepare(self, fc) -> None:
        """Host work before the frame's first kernel: arrays staged for upload."""

    def encode(self, fc) -> None:
        """Queue the pass's kernels on the frame context ``fc``."""
        raise NotImplementedError(f"pass {self.name} has nothing to encode")

    def __str__(self) -> str:
        d = f"  [{self.detail}]" if self.detail else ""
        return f"{self.name:<10} {self.ms:9.3f} ms  {self.kernel}:{'+'.join(self.entry)}{d}"


def cull(passes: list[Pass], outputs) -> list[Pass]:
    """The passes that contribute to ``outputs`` (resource names), in their order: walking
    back from the end, a pass is kept when something later reads what it writes."""
    need, keep = set(outputs), []
    for p in reversed(passes):
        if need.intersection(p.writes):
            keep.append(p)
            need.update(p.reads)
    return keep[::-1]


def check_order(passes: list[Pass], inputs) -> None:
    """Raise if a pass reads a resource that neither ``inputs`` nor an earlier pass gives."""
    have = set(inputs)
    for p in passes:
        missing = set(p.reads) - have - set(p.uploads)
        if missing:
            raise AssertionError(f"pass {p.name} reads {sorted(missing)} before any pass "
                                 "writes it")
        have.update(p.writes)


def early_groups(plan: list) -> tuple[list, list]:
    """``plan`` split for DeviceProfile.early_head: the passes that neither are shadow
    passes nor read (through the passes between) what one writes, nor write what one
    before them reads or writes, in order (the view's rasteriser, G-buffer, velocities),
    then the rest in order ([] where no pass is left over)."""
    early, late, late_reads, late_writes = [], [], set(), set()
    for p in plan:
        if (p.light >= 0 or late_writes.intersection(p.reads)
                or (late_reads | late_writes).intersection(p.writes)):
            late.append(p)
            late_reads.update(p.reads)
            late_writes.update(p.writes)
        else:
            early.append(p)
    return (early, late) if early and late else (plan, [])


def head_groups(plan: list) -> list[list]:
    """The groups the executor queues ``plan`` in with DeviceProfile.early_head, each after
    its own copy of what its passes staged (build_plan lists the plan in this order):

    1. the view's rasteriser (early_groups' passes up to the last that writes 'vis_id'), so
       the device rasterises while the host prepares the rest;
    2. the other early passes that the shadow maps' first reader (the shading) needs (the
       G-buffer);
    3. the shadow passes and that reader;
    4. the rest: the early passes nothing in 3 needs (the velocities and their tiles), then
       the late passes after the reader (the blur, the resolve).

    The host prepares and queues 4 while the device shades, so the frame's last kernels
    start sooner.  Without shadow passes, 1 and the rest of the plan."""
    early, late = early_groups(plan)
    cut = max((i + 1 for i, p in enumerate(early) if "vis_id" in p.writes), default=0)
    head, rest = early[:cut], early[cut:]
    reader = next((i for i, p in enumerate(late) if p.light < 0), None)
    if reader is None:
        return [g for g in (head, rest, late) if g]
    shading = late[:reader + 1]
    # walking back: a pass stays where the passes it would move past (3, and the passes
    # kept after it) read what it writes, or write what it reads or writes
    reads = {r for p in shading for r in p.reads}
    writes = {r for p in shading for r in p.writes}
    kept, deferred = [], []
    for p in reversed(rest):
        if writes.intersection(p.reads) or (reads | writes).intersection(p.writes):
            kept.append(p)
            reads.update(p.reads)
            writes.update(p.writes)
        else:
            deferred.append(p)
    return [g for g in (head, kept[::-1], shading, deferred[::-1] + late[reader + 1:]) if g]
