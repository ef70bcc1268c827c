"""`clshade render --frames`: numbered images and MP4s, interruption, and the options."""

import os
import sys

import numpy as np
import pytest
from PIL import Image

import clshade
from clshade.apps.cli import main

SIZE = (64, 36)


@pytest.fixture(scope="module")
def motion_scene(root):
    return root / "scenes" / "motion.toml"


def run(capsys, *args):
    code = main([str(a) for a in args])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_frames_to_numbered_pngs(tmp_path, capsys, motion_scene, renderer):
    code, out, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames", "3:5",
                         "-o", tmp_path / "shot.png")
    assert code == 0, err
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["shot_0003.png", "shot_0004.png", "shot_0005.png"]
    assert "3/3" in err and "wrote 3 frames" in out
    scene = clshade.load_scene(motion_scene)
    for f in (3, 5):
        got = np.asarray(Image.open(tmp_path / f"shot_{f:04d}.png"))
        want = renderer.render(scene, width=SIZE[0], height=SIZE[1], time=f / 30.0)
        assert np.array_equal(got, want), f
    a, b = (np.asarray(Image.open(tmp_path / f"shot_{f:04d}.png")) for f in (3, 4))
    assert not np.array_equal(a, b)  # time moved on
    code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames", "0:1",
                       "--fps", "24", "-o", tmp_path / "f-###.png")
    assert code == 0, err
    assert (tmp_path / "f-000.png").exists() and (tmp_path / "f-001.png").exists()


def test_an_interrupted_sequence_keeps_its_finished_frames(tmp_path, capsys, motion_scene,
                                                           monkeypatch):
    calls = []
    real = clshade.Renderer.render_frame

    def flaky(self, *a, **kw):
        calls.append(kw.get("time"))
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(self, *a, **kw)

    monkeypatch.setattr(clshade.Renderer, "render_frame", flaky)
    try:
        import imageio_ffmpeg  # noqa: F401
        outs = ("seq.png", "seq.mp4")
    except ImportError:  # no video writer here: the PNG sequence alone
        outs = ("seq.png",)
    for out in outs:
        calls.clear()
        code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames",
                           "0:9", "-o", tmp_path / out)
        assert code == 130 and "interrupted" in err
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["seq_0000.png", "seq_0001.png"]  # no partial frame, no partial video


def test_frames_to_mp4(tmp_path, capsys, motion_scene):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "clip.mp4"
    code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames", "0:4",
                       "--motion-blur", "4", "-o", out)
    assert code == 0, err
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert tuple(meta["size"]) == SIZE
    frames = [np.frombuffer(f, np.uint8).reshape(SIZE[1], SIZE[0], 3) for f in reader]
    assert len(frames) == 5
    assert frames[0].mean() > 10 and np.abs(frames[0].astype(int) - frames[4]).max() > 30
    assert [p.name for p in tmp_path.iterdir()] == ["clip.mp4"]
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's private mode


def test_mp4_without_imageio_ffmpeg_says_what_to_install(tmp_path, capsys, motion_scene,
                                                          monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import fails
    code, _, err = run(capsys, "render", motion_scene, "--frames", "0:2",
                       "-o", tmp_path / "clip.mp4")
    assert code == 2 and "imageio-ffmpeg" in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
    code, _, err = run(capsys, "render", motion_scene, "-o", tmp_path / "clip.mp4")
    assert code == 2 and "--frames" in err


def test_explain_names_the_motion_stages(tmp_path, capsys, motion_scene):
    code, out, _ = run(capsys, "render", motion_scene, "--size", "64x36", "--explain",
                       "-o", tmp_path / "a.png")
    assert code == 0
    assert "velocity" in out and "reconstruct" in out
    code, out, _ = run(capsys, "render", motion_scene, "--size", "64x36", "--explain",
                       "--motion-blur-method", "camera", "-o", tmp_path / "b.png")
    assert "camera_blur" in out and "velocity.cl" not in out
    code, out, _ = run(capsys, "render", motion_scene, "--size", "64x36", "--explain",
                       "--motion-blur-reference", "4", "-o", tmp_path / "c.png")
    assert "4 sub-frames" in out
    code, out, _ = run(capsys, "render", motion_scene, "--size", "64x36", "--explain",
                       "--motion-blur", "0", "-o", tmp_path / "d.png")
    assert "blur" not in out and "velocity" not in out


def test_png_compression_trades_size_for_time_and_keeps_the_pixels(tmp_path, capsys,
                                                                    motion_scene):
    sizes = {}
    for level in (0, 1, 9):
        d = tmp_path / str(level)
        d.mkdir()
        code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames",
                           "0:5", "--png-compression", level, "--encode-threads", 3,
                           "-o", d / "c.png")
        assert code == 0, err
        sizes[level] = sum(p.stat().st_size for p in d.iterdir())
        assert len(list(d.iterdir())) == 6
    assert sizes[0] > 2 * sizes[1] and sizes[0] > 2 * sizes[9]
    for f in range(6):
        a, b, c = (np.asarray(Image.open(tmp_path / str(lv) / f"c_{f:04d}.png"))
                   for lv in (0, 1, 9))
        assert np.array_equal(a, c) and np.array_equal(b, c)


def test_fast_png_is_the_same_image_with_isal_and_with_zlib(monkeypatch):
    import io
    import sys
    import zlib

    from clshade.apps import output

    rng = np.random.default_rng(3)
    image = (rng.random((37, 53, 3)) ** 3 * 255).astype(np.uint8)  # odd sizes, mostly dark
    with_isal = output.fast_png_bytes(image, 1, True)
    monkeypatch.setitem(sys.modules, "isal", None)  # (importing it raises ImportError)
    assert output.fast_deflate() is zlib.compress
    with_zlib = output.fast_png_bytes(image, 1, True)
    for data in (with_isal, with_zlib):
        png = Image.open(io.BytesIO(data))
        assert png.format == "PNG" and png.mode == "RGB"
        assert np.array_equal(np.asarray(png), image)


@pytest.mark.parametrize("args,key", [
    (["--png-compression", "12"], "--png-compression"),
    (["--png-compression", "3", "-o", "x.jpg"], "--png-compression"),
    (["--encode-threads", "0"], "--encode-threads"),
])
def test_encoding_options_are_checked(tmp_path, capsys, motion_scene, args, key):
    if "-o" not in args:
        args = [*args, "-o", "x.png"]
    args = [a if a not in ("x.png", "x.jpg") else str(tmp_path / a) for a in args]
    code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames", "0:1",
                       *args)
    assert code == 2 and key in err and len(err.strip().splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == []


def test_a_write_failure_in_the_encode_pool_is_one_line_and_stops(tmp_path, capsys,
                                                                  motion_scene, monkeypatch):
    import threading

    from clshade.apps import output
    from clshade.errors import OutputError

    real = output.save_atomic
    written = []
    lock = threading.Lock()

    def failing(image, path, *a):
        with lock:  # (the pool's threads call it side by side)
            if len(written) >= 2:
                raise OutputError(f"cannot write {path}: no space left on device")
            written.append(path)
        return real(image, path, *a)

    monkeypatch.setattr("clshade.apps.sequence.save_atomic", failing)
    code, _, err = run(capsys, "render", motion_scene, "--size", "64x36", "--frames", "0:9",
                       "--encode-threads", 4, "-o", tmp_path / "f.png")
    assert code == 3 and "no space left" in err and "Traceback" not in err, err
    names = sorted(p.name for p in tmp_path.iterdir())
    # whole frames only, none after the failure was seen (4 threads: which two came first
    # may vary), and no temporary file left
    assert len(names) == 2 and all(n.startswith("f_") and n.endswith(".png") for n in names)


@pytest.mark.parametrize("shape", [(1, 1), (3, 21845), (2, 21846), (37, 11), (64, 700)])
def test_fast_png_levels_hold_the_pixels(shape):
    """Levels 0 and 1 are written by clshade (unfiltered rows; level 0 as stored deflate
    blocks of at most 65535 bytes, whose boundaries these sizes straddle): Pillow decodes
    the same pixels, with the colour-space tags."""
    import io

    from clshade.apps.output import encode

    rng = np.random.default_rng(sum(shape))
    img = rng.integers(0, 256, (*shape, 3), dtype=np.uint8)
    for level in (0, 1):
        data = encode(img, ".png", True, level)
        im = Image.open(io.BytesIO(data))
        assert np.array_equal(np.asarray(im), img)
        assert "srgb" in im.info and abs(im.info["gamma"] - 0.45455) < 1e-6
    assert len(encode(img, ".png", None, 0)) > 3 * img.size // 3  # stored: no smaller


@pytest.mark.parametrize("dtype", [np.uint8, np.float32])
def test_files_written_in_pieces_are_the_files_encoded_whole(tmp_path, dtype):
    """save_atomic writes a sequence's fast formats in pieces, their pixels uncopied (the
    .npy's are the image's own memory): the same file bytes as encode(), an .npy with
    numpy's own header, and the pixels read back."""
    import io

    from clshade.apps.output import encode, encode_parts, save_atomic

    img = np.random.default_rng(3).integers(0, 256, (37, 53, 3)).astype(dtype)
    want = io.BytesIO()
    np.save(want, img)
    parts = encode_parts(img, ".npy")
    assert len(parts) == 2 and np.shares_memory(np.frombuffer(parts[1], np.uint8), img)
    assert b"".join(parts) == encode(img, ".npy") == want.getvalue()
    save_atomic(img, tmp_path / "f.npy")
    assert (tmp_path / "f.npy").read_bytes() == want.getvalue()
    assert np.array_equal(np.load(tmp_path / "f.npy"), img)
    if dtype is np.uint8:
        for level in (0, 1, 6):
            save_atomic(img, tmp_path / "f.png", True, level)
            assert (tmp_path / "f.png").read_bytes() == encode(img, ".png", True, level)
            assert np.array_equal(np.asarray(Image.open(tmp_path / "f.png")), img)
    assert sorted(p.name for p in tmp_path.iterdir()) == (
        ["f.npy", "f.png"] if dtype is np.uint8 else ["f.npy"])  # no temporaries left


def test_frames_read_into_reused_arrays_are_each_their_own(tmp_path, monkeypatch,
                                                            motion_scene):
    """render_sequence with a pool of reused arrays (what a GPU reads into, page-locked):
    each array is given to a new frame only once the frame written from it is done, so
    with slow writes on three threads every file still holds its own frame (with too few
    arrays, frame 1's file holds a later frame)."""
    import time

    from clshade.apps import sequence
    from clshade.apps.sequence import HostArrays, render_sequence

    r = clshade.Renderer()
    scene = clshade.load_scene(motion_scene)
    fps = scene.render.fps
    real = sequence.save_atomic
    made = []

    def slow(image, path, *a):
        time.sleep(0.05 * (int(path.stem[-2:]) % 3))  # writes finish out of order
        return real(image, path, *a)

    def make(shape):
        made.append(np.zeros(shape, np.uint8))
        return made[-1]

    monkeypatch.setattr(sequence, "save_atomic", slow)
    arrays = HostArrays(make)
    jobs = [(f, f / fps, tmp_path / f"f_{f:02d}.png") for f in range(14)]
    ov = dict(width=48, height=27, motion_blur=0)
    timings = render_sequence(lambda t, out: r.render_async(scene, out, time=t, **ov),
                              r.device_entry.label, jobs, None, None, 3, arrays=arrays,
                              shape=(27, 48, 3))
    assert sorted(timings) == list(range(14))
    for f, t, path in jobs:
        want = r.render(scene, time=t, **ov)
        assert np.array_equal(np.asarray(Image.open(path)), want), f
    assert len(made) == 2 * 3 + 2  # one array a frame that can be in flight, reused
    assert sum(len(v) for v in arrays.free.values()) == len(made)  # all given back
