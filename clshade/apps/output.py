"""Writing results: images saved atomically, frame-numbered paths, the video writer, and
the progress bar of long runs.  Shared by the command line, batch and figures (which import
this module, never each other)."""

from __future__ import annotations

import os
import re
import sys
import tempfile
import time
from pathlib import Path

from ..errors import OutputError, SceneError


def public(path) -> None:
    """mkstemp's file is private; an image or a video is not: the umask's usual mode."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def colour_space_chunks(srgb: bool) -> list[tuple[bytes, bytes]]:
    """PNG chunks saying how the values are encoded, so viewers show them as meant: sRGB
    (rendering intent perceptual, with its companion gAMA of 1 / 2.2) or linear (gAMA 1.0:
    viewers brighten it themselves)."""
    import struct

    if srgb:
        return [(b"sRGB", b"\x00"), (b"gAMA", struct.pack(">I", 45455))]
    return [(b"gAMA", struct.pack(">I", 100000))]


def png_colour_space(srgb: bool):
    """colour_space_chunks() for Pillow's PNG writer."""
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    for kind, data in colour_space_chunks(srgb):
        info.add(kind, data)
    return info


def exr_module():
    """OpenEXR's Python module, or a SceneError saying how to install it."""
    try:
        import OpenEXR
    except ImportError:
        raise SceneError("writing .exr needs OpenEXR (pip install OpenEXR, or "
                         "clshade[exr])") from None
    return OpenEXR


def write_exr(path, image) -> None:
    """A float32 RGB OpenEXR file (scanlines, ZIP compression) of ``image``: linear values."""
    import numpy as np

    exr = exr_module()
    header = {"compression": exr.ZIP_COMPRESSION, "type": exr.scanlineimage}
    with exr.File(header, {"RGB": np.ascontiguousarray(image, np.float32)}) as f:
        f.write(str(path))


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    import struct
    import zlib

    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)) & 0xFFFFFFFF))


def _png_parts(width: int, height: int, depth: int, srgb: bool | None,
               idat: bytes) -> list:
    """An RGB PNG of ``depth`` bits a channel, as the pieces of its file in order: the
    signature and small chunks, and ``idat`` itself, not copied (joining a frame's
    megabytes of pixels into one bytes object holds the GIL the whole copy, which a
    sequence's encoding threads then wait for in turn)."""
    import struct
    import zlib

    tags = b"".join(_png_chunk(k, d) for k, d in colour_space_chunks(srgb)) \
        if srgb is not None else b""
    head = (b"\x89PNG\r\n\x1a\n"
            + _png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, depth, 2, 0, 0, 0))
            + tags + struct.pack(">I", len(idat)) + b"IDAT")
    crc = struct.pack(">I", zlib.crc32(idat, zlib.crc32(b"IDAT")) & 0xFFFFFFFF)
    return [head, idat, crc + _png_chunk(b"IEND", b"")]


def _png(width: int, height: int, depth: int, srgb: bool | None,
         idat: bytes) -> bytes:
    """An RGB PNG of ``depth`` bits a channel: its signature and chunks around ``idat``."""
    return b"".join(_png_parts(width, height, depth, srgb, idat))


def _unfiltered_rows(samples):
    """PNG scanlines of (H, W*C*bytes) uint8 ``samples``: each row filter type 0 (none),
    then the row (an (H, 1 + W*C*bytes) array, a buffer zlib reads without a copy)."""
    import numpy as np

    h = samples.shape[0]
    raw = np.empty((h, 1 + samples.shape[1]), np.uint8)
    raw[:, 0] = 0
    raw[:, 1:] = samples
    return raw


def png16_bytes(image, srgb: bool | None = None) -> bytes:
    """A 16-bit RGB PNG of a float image in [0, 1] (round(65535 v)): Pillow writes 16 bits
    for grey images only, and the format is a few chunks of zlib-compressed rows."""
    import zlib

    import numpy as np

    h, w = image.shape[:2]
    rows = np.rint(np.clip(image, 0.0, 1.0) * 65535.0).astype(">u2").reshape(h, w * 3)
    data = _unfiltered_rows(rows.view(np.uint8).reshape(h, 6 * w))
    return _png(w, h, 16, srgb, zlib.compress(data, 6))


def fast_deflate():
    """The zlib-format compressor of PNG level 1: ISA-L's (python-isal: faster than zlib's
    level 1 at about its size, bench/test_sequence.py's test_png_encoders) where installed,
    else zlib's."""
    try:
        from isal import isal_zlib
    except ImportError:  # (a platform without isal's wheels)
        import zlib

        return zlib.compress
    return isal_zlib.compress


def fast_png_bytes(image, level: int, srgb: bool | None = None, deflate=None) -> bytes:
    """An 8-bit RGB PNG of ``image`` written for speed (``level`` 0 or 1): rows with no
    filter, so no per-pixel work before the compressor (Pillow's adaptive filters cost
    more than zlib's level 1 itself); level 0 zlib's stored blocks, level 1 compressed by
    ``deflate(data, 1)`` (default: fast_deflate())."""
    return b"".join(fast_png_parts(image, level, srgb, deflate))


def fast_png_parts(image, level: int, srgb: bool | None = None, deflate=None) -> list:
    """fast_png_bytes() as the pieces of the file (_png_parts), uncopied."""
    import zlib

    h, w = image.shape[:2]
    data = _unfiltered_rows(image.reshape(h, 3 * w))
    return _png_parts(w, h, 8, srgb, zlib.compress(data, 0) if level == 0
                      else (deflate or fast_deflate())(data, 1))


def encode(image, suffix: str, srgb: bool | None = None,
           compression: int | None = None) -> bytes:
    """The bytes of a ``suffix`` file (.png, .jpg, .npy, ...) holding ``image``: a uint8
    image through Pillow, a float one with 16 bits a channel (PNG); .npy holds the array as
    it is.  ``srgb`` (PNG): tag the values as sRGB or as linear; ``compression`` (8-bit PNG):
    zlib's level, 0 (fastest, largest) .. 9 (None: Pillow's default, 6); 0 and 1, the
    levels asked for speed, through fast_png_bytes."""
    return b"".join(encode_parts(image, suffix, srgb, compression))


def encode_parts(image, suffix: str, srgb: bool | None = None,
                 compression: int | None = None) -> list:
    """encode() as the pieces of the file, in order: the formats written for speed
    (.npy, PNG levels 0 and 1) leave their large pieces uncopied (the .npy's pixels are
    ``image``'s own memory: write them before ``image`` changes)."""
    import io

    from PIL import Image

    suffix = suffix.lower()
    buf = io.BytesIO()
    if suffix == ".npy":
        import numpy as np

        if not image.flags.c_contiguous or image.dtype.hasobject:
            np.save(buf, image)
            return [buf.getvalue()]
        np.lib.format.write_array_header_1_0(
            buf, np.lib.format.header_data_from_array_1_0(image))
        return [buf.getvalue(), memoryview(image).cast("B")]
    elif image.dtype.kind == "f":  # a 16-bit PNG
        return [png16_bytes(image, srgb)]
    elif suffix == ".png" and compression in (0, 1) and image.ndim == 3 \
            and image.shape[2] == 3:
        return fast_png_parts(image, int(compression), srgb)
    elif suffix == ".png":
        kw = {} if compression is None else {"compress_level": int(compression)}
        if srgb is not None:
            kw["pnginfo"] = png_colour_space(srgb)
        Image.fromarray(image).save(buf, format="PNG", **kw)
    else:
        fmt = Image.registered_extensions().get(suffix)
        if fmt is None:
            raise OSError(f"no image format for {suffix!r}")
        Image.fromarray(image).save(buf, format=fmt)
    return [buf.getvalue()]


def _through_temporary(output: Path, write) -> None:
    """``write(tmp)`` into a temporary file beside ``output``, then renamed into place: a
    failed write leaves no partial file and never touches an existing one."""
    tmp = temporary_beside(output)
    try:
        public(tmp)
        write(tmp)
        os.replace(tmp, output)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(f"cannot write {output}: {_reason(exc)}") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_atomic(data, output: Path) -> None:
    """``data`` (bytes, or a list of bytes-like pieces written in order: encode_parts())
    written to ``output`` through a temporary file beside it, renamed into place: a failed
    write leaves no partial file and never touches an existing one."""
    parts = [data] if isinstance(data, (bytes, bytearray, memoryview)) else data

    def write(tmp):
        with open(tmp, "wb") as f:
            for part in parts:
                f.write(part)

    _through_temporary(Path(output), write)


def save_atomic(image, output: Path, srgb: bool | None = None,
                compression: int | None = None) -> tuple[float, float]:
    """Write ``image`` to ``output`` (encode(), then write_atomic(); an .exr through
    OpenEXR, float32 linear values): a failed write leaves no partial file and never
    touches an existing one.  Returns the milliseconds spent encoding and writing."""
    output = Path(output)
    if output.suffix.lower() == ".exr":
        t0 = time.perf_counter()
        _through_temporary(output, lambda tmp: write_exr(tmp, image))
        return 0.0, (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    try:
        data = encode_parts(image, output.suffix, srgb, compression)
    except OSError as exc:
        raise OutputError(f"cannot write {output}: {_reason(exc)}") from None
    t1 = time.perf_counter()
    write_atomic(data, output)
    return (t1 - t0) * 1e3, (time.perf_counter() - t1) * 1e3


def png_bytes(image, srgb: bool | None = None) -> bytes:
    """The PNG encoding of a uint8 image (for writing to standard output)."""
    return encode(image, ".png", srgb)


def temporary_beside(output: Path, suffix: str | None = None) -> str:
    """A new empty file next to ``output`` (its name hidden), to write and rename into place."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{output.name}.", dir=output.parent,
                                   suffix=output.suffix if suffix is None else suffix)
    except OSError as exc:
        raise OutputError(f"cannot write {output}: {_reason(exc)}") from None
    os.close(fd)
    return tmp


def _reason(exc: OSError) -> str:
    return (exc.strerror or str(exc)).rstrip(".").lower() if exc.strerror else str(exc)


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
    """Progress of a long run on stderr: on a terminal a bar redrawn in place with the rate
    and time left (tqdm); into a file or a pipe, plain lines (each tenth of the run and the
    last), so logs hold no carriage returns.  ``close()`` ends the bar's line, so whatever is
    printed next (an error, 'interrupted') starts a line of its own."""

    def __init__(self, total: int, unit: str = "frame", enabled: bool = True) -> None:
        self.total, self.enabled, self._bar, self._shown = max(total, 1), enabled, None, -1
        self._t0 = time.perf_counter()
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, unit=unit, file=sys.stderr, leave=True,
                             dynamic_ncols=True)

    def update(self, done: int, text: str) -> None:
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.set_postfix_str(text, refresh=False)
            self._bar.update(done - self._bar.n)
            return
        step = 10 * done // self.total
        if step > self._shown or done == self.total:
            self._shown = step
            elapsed = time.perf_counter() - self._t0
            left = elapsed / done * (self.total - done) if done else 0.0
            sys.stderr.write(f"{text}: {done}/{self.total}, {elapsed:.1f} s, "
                             f"about {left:.0f} s left\n")
            sys.stderr.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self.enabled = False


class EncodePool:
    """Frames encoded and written off the render thread: ``submit`` hands a frame to one of
    ``workers`` threads (zlib and Pillow's encoders release the GIL, so they run side by
    side) and waits only when ``2 workers`` frames are in flight, so memory stays bounded;
    ``close`` waits for the rest.  The first failure (a full disk, say) is raised by the
    next ``submit`` or by ``close``, and nothing more is written after it."""

    def __init__(self, workers: int, write) -> None:
        from concurrent.futures import ThreadPoolExecutor

        self.write, self.limit = write, 2 * max(1, workers)
        self.pool = ThreadPoolExecutor(max_workers=max(1, workers),
                                       thread_name_prefix="clshade-encode")
        self.pending: list = []
        self.failed = False

    def _run(self, *args) -> None:
        if self.failed:  # a frame queued before another's write failed: not written
            return
        try:
            self.write(*args)
        except BaseException:
            self.failed = True
            raise

    def submit(self, *args) -> None:
        self._reap(block=len(self.pending) >= self.limit)
        self.pending.append(self.pool.submit(self._run, *args))

    def _reap(self, block: bool) -> None:
        while self.pending and (block or self.pending[0].done()):
            self.pending.pop(0).result()  # (raises the write's error)
            block = False

    def close(self) -> None:
        try:
            while self.pending:
                self.pending.pop(0).result()
        finally:
            self.pool.shutdown(wait=True, cancel_futures=True)
