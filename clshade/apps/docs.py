"""The docs' generated plan blocks: a frame's passes as a diagram and as --explain lists them.

In a Markdown page, the lines between

    <!-- plan: scenes/motion.toml -->
    <!-- end plan -->

are the plan of a frame of that scene (its own [render] settings, a default DeviceProfile):
a Mermaid flowchart of passes and the buffers between them, then the passes as
``clshade render --explain`` prints them.  ``python -m clshade.apps.docs [--check] PAGE.md``
rewrites the blocks (or lists the stale ones and exits 1); tests/test_docs.py checks them.
"""

from __future__ import annotations

import re
import sys

from ..excerpts import refresh_pages
from ..gpu.profile import DeviceProfile
from ..motion.plan import motion_plan
from ..paths import kernel_dir
from ..pipeline import build_plan, describe, diagram
from ..scene.loader import load_scene

_BLOCK = re.compile(r"(<!-- plan: (\S+) -->\n)(.*?)(<!-- end plan -->)", re.S)


def plan_block(scene_path: str) -> str:
    root = kernel_dir().parent
    scene = load_scene(root / scene_path)
    st = scene.render
    plan = build_plan(scene, st, motion_plan(scene, st), DeviceProfile())
    explain = "\n".join("    " + ln for ln in describe(plan).splitlines())
    return f"```mermaid\n{diagram(plan)}\n```\n\n{explain}\n"


def refresh(text: str) -> tuple[str, list[str]]:
    """The page with its plan blocks regenerated, and the scenes whose blocks changed."""
    changed = []

    def sub(m):
        body = plan_block(m.group(2))
        if body != m.group(3):
            changed.append(m.group(2))
        return m.group(1) + body + m.group(4)

    return _BLOCK.sub(sub, text), changed


def main(argv: list[str] | None = None) -> int:
    return refresh_pages(sys.argv[1:] if argv is None else argv, refresh, "plan block")


if __name__ == "__main__":
    raise SystemExit(main())
