"""Writing results: images saved atomically, frame-numbered paths, the video writer, and
the progress bar of long runs.  Shared by the command line, batch and figures (which import
this module, never each other)."""

from __future__ import annotations

import os
import re
import sys
import tempfile
from pathlib import Path

from ..errors import SceneError


def public(path) -> None:
    """mkstemp's file is private; an image or a video is not: the umask's usual mode."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def save_atomic(image, output: Path) -> None:
    """Write ``image`` (a numpy array) to ``output`` through a temporary file renamed into
    place: a failed write leaves no partial file and never touches an existing one."""
    from PIL import Image

    output = Path(output)
    fd, tmp = tempfile.mkstemp(prefix=f".{output.name}.", suffix=output.suffix,
                               dir=output.parent)
    os.close(fd)
    try:
        public(tmp)
        Image.fromarray(image).save(tmp)
        os.replace(tmp, output)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def frame_path(output: Path, frame: int) -> Path:
    """OUT with its run of '#' (or a printf field such as %05d) replaced by the zero-padded
    frame, else OUT_0001.ext."""
    name = output.name
    m = re.search(r"%0?\d*d", name)
    if m:
        return output.with_name(name[:m.start()] + m.group(0) % frame + name[m.end():])
    if "#" in name:
        start = name.index("#")
        end = start
        while end < len(name) and name[end] == "#":
            end += 1
        return output.with_name(f"{name[:start]}{frame:0{end - start}d}{name[end:]}")
    return output.with_name(f"{output.stem}_{frame:04d}{output.suffix}")


def video_writer_module():
    """imageio_ffmpeg, or a SceneError saying how to install it."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise SceneError("writing .mp4 needs imageio-ffmpeg (pip install imageio-ffmpeg, or "
                         "clshade[video]); numbered PNGs need nothing") from None
    return imageio_ffmpeg


class Progress:
    """A progress bar on stderr: ``[#####    ] TEXT``, redrawn in place."""

    def __init__(self, total: int, width: int = 24, enabled: bool = True) -> None:
        self.total, self.width, self.enabled = max(total, 1), width, enabled

    def update(self, done: int, text: str) -> None:
        if self.enabled:
            bar = "#" * (self.width * done // self.total)
            sys.stderr.write(f"\r[{bar:<{self.width}}] {text}")
            sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()
