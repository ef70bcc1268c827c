"""Failures a user meets beyond a bad scene value: the disk refusing the output, files that
are not what they say, flags that would do nothing, first contact with the command line.
Each ends in one line on stderr, a documented exit status, no traceback, no partial file and
nothing existing overwritten."""

import errno
import os

import numpy as np
import pytest
import trimesh
from PIL import Image

import clshade
from clshade.apps.cli import main

SCENE = """
[render]
width = 32
height = 18
[[lights]]
type = "point"
position = [1.0, 3.0, 2.0]
[[objects]]
mesh = {mesh!r}
"""


def run(capsys, *args):
    code = main([str(a) for a in args])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def one_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def scene_with(tmp_path, mesh: str):
    p = tmp_path / "scene.toml"
    p.write_text(SCENE.format(mesh=str(mesh)))
    return p


# ------------------------------------------------------------------ the disk

def test_a_folder_that_refuses_files(tmp_path, capsys, monkeypatch):
    """A read-only folder (made so for the process, as root may write anywhere): exit 3."""
    import tempfile

    def refuse(*a, **k):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    out = tmp_path / "out.png"
    code, _, err = run(capsys, "render", "demo", "--size", "32x18", "-o", out)
    assert code == 3
    assert "cannot write" in one_line(err) and "permission denied" in err and str(out) in err
    assert not out.exists()


def test_a_full_disk_leaves_the_existing_image_and_no_temporary(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out.png"
    out.write_bytes(b"the picture from before")

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Image.Image, "save", full)
    code, _, err = run(capsys, "render", "demo", "--size", "32x18", "-o", out)
    assert code == 3 and "no space left on device" in one_line(err)
    assert out.read_bytes() == b"the picture from before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.png"]


def test_a_disk_that_fills_during_a_sequence_keeps_the_frames_written(tmp_path, capsys,
                                                                    monkeypatch):
    saves = []
    real = Image.Image.save

    def fills(self, fp, *a, **k):
        saves.append(fp)
        if len(saves) > 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, fp, *a, **k)

    monkeypatch.setattr(Image.Image, "save", fills)
    code, _, err = run(capsys, "render", "motion", "--size", "32x18", "--frames", "0:4",
                       "-o", tmp_path / "f.png")
    assert code == 3 and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("clshade: cannot write")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f_0000.png", "f_0001.png"]


# ------------------------------------------------------------------ files that are not meshes

def _bad_meshes(tmp_path):
    box = tmp_path / "box.stl"
    trimesh.creation.box().export(box)
    (tmp_path / "cut.stl").write_bytes(box.read_bytes()[:300])
    Image.new("RGB", (4, 4)).save(tmp_path / "photo.png")
    (tmp_path / "photo.png").rename(tmp_path / "photo.obj")
    (tmp_path / "folder.obj").mkdir()
    (tmp_path / "nan.obj").write_text("v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "huge.obj").write_text("v 0 0 0\nv 1 0 1e39\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "empty.ply").write_bytes(b"")
    (tmp_path / "nomtl.obj").write_text("mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "badface.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n")  # (found by tests/test_fuzz.py)
    return {"cut.stl": "truncated", "photo.obj": "a PNG image", "folder.obj": "folder",
            "nan.obj": "NaN or infinity", "huge.obj": "NaN or infinity",
            "empty.ply": "an empty file", "badface.ply": "refers to vertex 9",
            "nomtl.obj": "material library gone.mtl",
            "sphre": "did you mean the primitive 'sphere'"}


def test_mesh_files_that_are_not_what_they_say(tmp_path, capsys):
    for name, words in _bad_meshes(tmp_path).items():
        code, _, err = run(capsys, "render", scene_with(tmp_path, name), "-o",
                           tmp_path / "o.png")
        line = one_line(err)  # no numpy warnings either
        assert code == 2 and words in line and name in line, line
    assert not (tmp_path / "o.png").exists()


def test_a_folder_given_as_the_scene(tmp_path, capsys):
    code, _, err = run(capsys, "render", tmp_path, "-o", tmp_path / "o.png")
    assert code == 2 and "is a folder, not a scene file" in one_line(err)


# ------------------------------------------------------------------ flags and first contact

@pytest.mark.parametrize("flag,value,needs", [
    ("--timings", "t.json", "--frames"), ("--ray-workers", "2", "--ray"),
    ("--ray-gpus", "1", "--ray"), ("--ray-chunk", "4", "--ray")])
def test_ray_flags_without_ray(tmp_path, capsys, flag, value, needs):
    code, _, err = run(capsys, "render", "demo", flag, value, "-o", tmp_path / "o.png")
    assert code == 2 and flag in one_line(err) and needs in err
    assert not (tmp_path / "o.png").exists()


def test_version_and_a_bare_command(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.strip() == f"clshade {clshade.__version__}"
    code, out, _ = run(capsys)
    assert code == 2 and "render" in out and "figures" in out and "info" in out


def test_info_lists_the_devices_when_the_choice_names_none(capsys, monkeypatch):
    monkeypatch.setenv("CLSHADE_DEVICE", "no-such-device")
    code, out, _ = run(capsys, "info")
    assert code == 2 and "device 0" in out and "cannot choose" in out and "no-such-device" in out


def test_pyopencl_ctx_is_honoured(monkeypatch):
    from clshade.gpu.device import enumerate_devices, pick_device

    monkeypatch.delenv("CLSHADE_DEVICE", raising=False)
    last = enumerate_devices()[-1]
    monkeypatch.setenv("PYOPENCL_CTX", f"{last.platform_index}:{last.device_index}")
    assert pick_device().index == last.index
    monkeypatch.setenv("PYOPENCL_CTX", "99:0")
    with pytest.raises(clshade.DeviceError, match="PYOPENCL_CTX"):
        pick_device()


def test_a_scene_with_a_byte_order_mark(tmp_path, renderer):
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + SCENE.format(mesh="sphere").encode())
    assert renderer.render(clshade.load_scene(p)).max() > 0


def test_bundled_scenes_by_name(tmp_path, monkeypatch):
    from clshade.scene.loader import bundled_scenes

    monkeypatch.chdir(tmp_path)  # anywhere: not only from the repository's root
    assert {"demo", "motion", "shadows"} <= set(bundled_scenes())
    assert clshade.load_scene("demo").lights == clshade.load_scene("demo.toml").lights
    with pytest.raises(clshade.SceneError, match="no such scene file"):
        clshade.load_scene("dmeo")


def test_a_bug_in_clshade_asks_for_a_report(tmp_path, capsys, monkeypatch):
    from clshade.renderer import Renderer

    def broken(self, *a, **k):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(Renderer, "render_frame", broken)
    code, _, err = run(capsys, "render", "demo", "-o", tmp_path / "o.png")
    assert code == 70 and "Traceback" in err and "please report it" in err.splitlines()[-1]


def test_progress_in_a_log_is_plain_lines(tmp_path, capsys):
    code, _, err = run(capsys, "render", "motion", "--size", "32x18", "--frames", "0:2",
                       "-o", tmp_path / "f.png")
    assert code == 0 and "\r" not in err
    assert err.strip().splitlines()[-1].startswith("frame 2: 3/3")
    assert all(os.path.exists(tmp_path / f"f_000{i}.png") for i in range(3))
    assert np.asarray(Image.open(tmp_path / "f_0002.png")).std() > 0


# ------------------------------------------------------------------ the Python API

def test_a_misspelt_setting_fails_at_the_call_with_the_names(renderer):
    s = clshade.load_scene("demo")
    with pytest.raises(TypeError, match=r"'shadingg' \(did you mean 'shading'\?\).*supersample"):
        renderer.render(s, shadingg="blinn")
    with pytest.raises(TypeError, match="unknown render setting 'widht'"):
        renderer.plan(s, widht=10)


def test_api_errors_speak_of_the_api(tmp_path, monkeypatch):
    import sys

    from clshade.apps.batch import render_on_ray

    monkeypatch.setitem(sys.modules, "ray", None)  # as if Ray were not installed
    with pytest.raises(clshade.SceneError) as e:
        render_on_ray("demo", range(1), {0: tmp_path / "f.png"}, fps=30.0, overrides={})
    assert "render_on_ray() needs Ray" in str(e.value) and "--ray" not in str(e.value)


# ------------------------------------------------------------------ outputs

def test_outputs_say_their_colour_space_and_no_srgb_undoes_a_scene(tmp_path, capsys):
    srgb_scene = tmp_path / "srgb.toml"
    srgb_scene.write_text(SCENE.format(mesh="sphere").replace("[render]", "[render]\nsrgb = true"))
    a, b, c = (tmp_path / n for n in ("a.png", "b.png", "c.png"))
    assert main(["render", str(srgb_scene), "-o", str(a)]) == 0
    assert main(["render", str(srgb_scene), "--no-srgb", "-o", str(b)]) == 0
    assert main(["render", str(scene_with(tmp_path, "sphere")), "-o", str(c)]) == 0
    capsys.readouterr()
    ia, ib, ic = (Image.open(p) for p in (a, b, c))
    assert "srgb" in ia.info and ib.info.get("gamma") == 1.0 and "srgb" not in ib.info
    assert np.array_equal(np.asarray(ib), np.asarray(ic))  # --no-srgb: the linear image
    assert np.asarray(ia).mean() > np.asarray(ib).mean()   # the sRGB one is brighter


def test_float_output_and_standard_output(tmp_path, capsys, renderer):
    s = scene_with(tmp_path, "sphere")
    assert main(["render", str(s), "-o", str(tmp_path / "f.npy")]) == 0
    lin = np.load(tmp_path / "f.npy")
    want = renderer.render_float(clshade.load_scene(s))
    assert lin.dtype == np.float32 and np.array_equal(lin, want)
    capsys.readouterr()
    import io
    import sys

    buf = io.BytesIO()

    class Out:
        buffer = buf

    real = sys.stdout
    sys.stdout = Out()
    try:
        assert main(["render", str(s), "-o", "-"]) == 0
    finally:
        sys.stdout = real
    img = np.asarray(Image.open(io.BytesIO(buf.getvalue())))
    assert np.array_equal(img, np.rint(want * 255).astype(np.uint8))
    assert "wrote standard output" in capsys.readouterr().err
    code, _, err = run(capsys, "render", s, "--frames", "0:1", "-o", tmp_path / "f.exr")
    assert code == 2 and ".exr takes one frame" in one_line(err)
    # a sequence's .npy holds each frame's 8-bit image, unencoded: the PNG's pixels
    d = tmp_path / "seq"
    d.mkdir()
    for suffix in (".npy", ".png"):
        assert main(["render", str(s), "--frames", "0:1", "-o", str(d / f"f{suffix}")]) == 0
    for f in range(2):
        arr = np.load(d / f"f_{f:04d}.npy")
        assert arr.dtype == np.uint8 and arr.shape == img.shape
        assert np.array_equal(arr, np.asarray(Image.open(d / f"f_{f:04d}.png")))


def test_an_unreachable_ray_cluster(tmp_path, capsys):
    """Ray retries an address that does not answer for minutes; clshade asks first."""
    pytest.importorskip("ray")
    import socket

    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    code, _, err = run(capsys, "render", "motion", "--size", "16x9", "--frames", "0:1",
                       "--ray", f"127.0.0.1:{port}", "-o", tmp_path / "f.png")
    assert code == 4 and f"cannot reach a Ray cluster at 127.0.0.1:{port}" in one_line(err)
    assert not list(tmp_path.iterdir())


def _png_rgb16(data: bytes):
    """A 16-bit RGB PNG's samples, decoded here (Pillow reads 16-bit colour as 8 bits)."""
    import struct
    import zlib

    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == struct.unpack(
            ">I", data[pos + 8 + n:pos + 12 + n])[0]
        chunks[kind] = chunks.get(kind, b"") + body
        pos += 12 + n
    w, h, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert (depth, colour) == (16, 2)
    raw = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(h, 1 + 6 * w)
    assert (raw[:, 0] == 0).all()
    return raw[:, 1:].copy().view(">u2").reshape(h, w, 3).astype(np.uint16), chunks


def test_a_16_bit_png(tmp_path, capsys, renderer):
    s = scene_with(tmp_path, "sphere")
    out = tmp_path / "deep.png"
    assert main(["render", str(s), "--bit-depth", "16", "--srgb", "-o", str(out)]) == 0
    got, chunks = _png_rgb16(out.read_bytes())
    want = renderer.render_float(clshade.load_scene(s), srgb=True)
    assert np.array_equal(got, np.rint(want * 65535).astype(np.uint16))
    assert b"sRGB" in chunks and (got % 257 != 0).any()  # values 8 bits cannot hold
    for args, word in ((["-o", tmp_path / "d.jpg"], "for PNG"),
                       (["--frames", "0:1", "-o", tmp_path / "f.png"], "one frame at a time")):
        code, _, err = run(capsys, "render", s, "--bit-depth", "16", *args)
        assert code == 2 and word in one_line(err)


def test_an_exr_holds_the_linear_float_image(tmp_path, capsys, renderer, monkeypatch):
    OpenEXR = pytest.importorskip("OpenEXR")
    s = tmp_path / "srgb.toml"
    s.write_text(SCENE.format(mesh="sphere").replace("[render]", "[render]\nsrgb = true"))
    out = tmp_path / "f.exr"
    assert main(["render", str(s), "-o", str(out)]) == 0
    with OpenEXR.File(str(out)) as f:
        got = f.channels()["RGB"].pixels
    want = renderer.render_float(clshade.load_scene(s), srgb=False)  # linear, not sRGB
    assert got.dtype == np.float32 and np.array_equal(got, want)
    capsys.readouterr()
    code, _, err = run(capsys, "render", s, "--srgb", "-o", tmp_path / "g.exr")
    assert code == 2 and "linear" in one_line(err)
    import sys

    monkeypatch.setitem(sys.modules, "OpenEXR", None)
    code, _, err = run(capsys, "render", s, "-o", tmp_path / "h.exr")
    assert code == 2 and "pip install OpenEXR" in one_line(err)
    assert not (tmp_path / "g.exr").exists() and not (tmp_path / "h.exr").exists()


def test_a_reader_trimesh_cannot_import(tmp_path, capsys, monkeypatch):
    """trimesh may take a file for a format whose reader needs a missing module (seen:
    charset_normalizer): the file's error, not the module's."""
    import trimesh

    def missing(*a, **k):
        raise ModuleNotFoundError("No module named 'charset_normalizer'",
                                  name="charset_normalizer")

    monkeypatch.setattr(trimesh, "load", missing)
    (tmp_path / "m.obj").write_text("v 0 0 0\n")
    code, _, err = run(capsys, "render", scene_with(tmp_path, "m.obj"), "-o", tmp_path / "o.png")
    line = one_line(err)
    assert code == 2 and "m.obj" in line and "cannot read it as a mesh" in line
    assert "charset_normalizer" not in line


def test_progress_on_a_terminal_is_a_bar_with_the_time_left(monkeypatch, capsys):
    import sys

    from clshade.apps.output import Progress

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    bar = Progress(4)
    for k in range(1, 5):
        bar.update(k, f"frame {k}")
    bar.close()
    print("clshade: interrupted", file=sys.stderr)
    err = capsys.readouterr().err
    assert "\r" in err and "4/4" in err and "frame 4" in err and "<" in err  # tqdm's ETA
    assert "\nclshade: interrupted" in err  # on a line of its own after the bar
