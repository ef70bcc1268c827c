"""Code excerpts in the docs, pulled from the shipped sources so they cannot drift.

In a source file, an excerpt is the lines between two marker comments:

    /* excerpt: phong-terms */          (kernels: C comments)
    ...
    /* end excerpt */
    # excerpt: motion-plan              (Python)
    ...
    # end excerpt

In a Markdown page, a fenced block right after an HTML comment naming the file and excerpt
holds a copy:

    <!-- excerpt: kernels/lighting.h phong-terms -->
    ```c
    ...
    ```

``python -m clshade.excerpts [--check] PAGE.md ...`` rewrites each such block from its source
(or, with --check, lists the blocks that differ and exits 1); tests/test_docs.py runs the check.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_START = re.compile(r"^\s*(?:/\*|#)\s*excerpt:\s*([\w-]+)\s*(?:\*/)?\s*$")
_END = re.compile(r"^\s*(?:/\*|#)\s*end excerpt\s*(?:\*/)?\s*$")
_REF = re.compile(r"<!--\s*excerpt:\s*(\S+)\s+([\w-]+)\s*-->\n```(\w*)\n(.*?)```", re.S)


class ExcerptError(Exception):
    pass


def excerpt(path: str, name: str) -> str:
    """The lines of excerpt ``name`` in ``path`` (relative to the repository), dedented."""
    src = ROOT / path
    if not src.is_file():
        raise ExcerptError(f"{path}: no such file")
    lines, inside = [], False
    for line in src.read_text().splitlines():
        m = _START.match(line)
        if m and m.group(1) == name:
            inside = True
            continue
        if inside and _END.match(line):
            break
        if inside and not _START.match(line):
            lines.append(line)
    else:
        if not inside:
            raise ExcerptError(f"{path}: no excerpt named {name!r}")
        raise ExcerptError(f"{path}: excerpt {name!r} has no end marker")
    indent = min((len(x) - len(x.lstrip()) for x in lines if x.strip()), default=0)
    return "\n".join(x[indent:] for x in lines) + "\n"


def refresh(text: str) -> tuple[str, list[str]]:
    """The page with every excerpt block replaced from its source, and the blocks that
    changed (as 'file name')."""
    changed = []

    def sub(m):
        path, name, lang, body = m.groups()
        code = excerpt(path, name)
        if code != body:
            changed.append(f"{path} {name}")
        return f"<!-- excerpt: {path} {name} -->\n```{lang}\n{code}```"

    return _REF.sub(sub, text), changed


def refresh_pages(args: list[str], refresh_text, what: str) -> int:
    """``[--check] PAGE.md ...``: rewrite each page's generated blocks with ``refresh_text``
    (text -> (new text, the blocks that changed)), or with --check list the stale ones and
    return 1; 2 where a block cannot be made."""
    check = "--check" in args
    stale = []
    for page in (Path(a) for a in args if a != "--check"):
        try:
            new, changed = refresh_text(page.read_text())
        except ExcerptError as exc:
            print(f"{page}: {exc}", file=sys.stderr)
            return 2
        if check:
            stale += [f"{page}: {c}" for c in changed]
        elif changed:
            page.write_text(new)
            print(f"{page}: refreshed {len(changed)} {what}(s)")
    for s in stale:
        print(f"stale {what}: {s}", file=sys.stderr)
    return 1 if stale else 0


def main(argv: list[str] | None = None) -> int:
    return refresh_pages(sys.argv[1:] if argv is None else argv, refresh, "excerpt")


if __name__ == "__main__":
    raise SystemExit(main())
