"""Fuzzing the inputs: scene files and mesh files, mutated (truncated, bytes flipped, odd
tokens and extreme numbers put in), either load and render or end in one clean line with
exit status 2, never a traceback, a warning or a hang.  CLSHADE_FUZZ_EXAMPLES sets how many
examples each runs (the default keeps the suite quick; docs/precision.md gives a long run)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import clshade
from clshade.apps.cli import main

EXAMPLES = int(os.environ.get("CLSHADE_FUZZ_EXAMPLES", "40"))
SCENE = b"""[render]
width = 16
height = 9
shadow_map_size = 16
[camera]
position = [0.0, 1.0, 4.0]
target = [0.0, 0.5, 0.0]
[[lights]]
type = "spot"
position = [1.0, 3.0, 1.0]
direction = [-0.2, -1.0, -0.2]
shadows = true
[[objects]]
mesh = { type = "sphere", segments = 12 }
translate = [0.0, 0.5, 0.0]
[objects.material]
diffuse = [0.8, 0.2, 0.2]
[[objects]]
mesh = "plane"
"""
TOKENS = [b"nan", b"inf", b"-1", b"0", b"1e39", b"-1e39", b"[", b"]", b"{", b'"', b"=", b"\n",
          b"true", b"\"sphere\"", b"[1, 2]", b"\xff", b"\x00", b"99999999999999999999"]


def mutations():
    op = st.sampled_from(["truncate", "flip", "insert", "delete"])
    return st.lists(st.tuples(op, st.integers(0, 10**6), st.integers(0, 255),
                              st.sampled_from(TOKENS)), min_size=1, max_size=4)


def mutate(data: bytes, ops) -> bytes:
    for op, pos, byte, token in ops:
        if not data:
            break
        i = pos % len(data)
        if op == "truncate":
            data = data[:i]
        elif op == "flip":
            data = data[:i] + bytes([data[i] ^ (byte or 1)]) + data[i + 1:]
        elif op == "insert":
            data = data[:i] + token + data[i:]
        else:
            data = data[:i] + data[i + 1 + byte % 8:]
    return data


def _check(code: int, err: str, out: Path) -> None:
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err and "Warning" not in err, err
    if code:
        assert len(err.strip().splitlines()) == 1 and err.startswith("clshade: "), err
        assert not out.exists()


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(ops=mutations())
def test_mutated_scene_files(tmp_path_factory, capfd, ops):
    d = tmp_path_factory.mktemp("scene")
    scene, out = d / "s.toml", d / "o.png"
    scene.write_bytes(mutate(SCENE, ops))
    code = main(["render", str(scene), "-o", str(out)])
    _check(code, capfd.readouterr().err, out)


def _mesh_files(d: Path) -> dict[str, bytes]:
    m = trimesh.creation.icosphere(subdivisions=1)
    out = {}
    for ext in ("obj", "stl", "ply", "off", "glb"):
        p = d / f"m.{ext}"
        m.export(p)
        out[ext] = p.read_bytes()
    return out


@pytest.fixture(scope="module")
def mesh_files(tmp_path_factory):
    return _mesh_files(tmp_path_factory.mktemp("meshes"))


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(ext=st.sampled_from(["obj", "stl", "ply", "off", "glb"]), ops=mutations())
def test_mutated_mesh_files(tmp_path_factory, capfd, mesh_files, ext, ops):
    d = tmp_path_factory.mktemp("mesh")
    (d / f"m.{ext}").write_bytes(mutate(mesh_files[ext], ops))
    scene, out = d / "s.toml", d / "o.png"
    scene.write_bytes(SCENE.replace(b'mesh = "plane"', f'mesh = "m.{ext}"'.encode()))
    code = main(["render", str(scene), "-o", str(out)])
    _check(code, capfd.readouterr().err, out)


def test_the_unmutated_inputs_render(tmp_path, mesh_files):
    for ext, data in mesh_files.items():
        (tmp_path / f"m.{ext}").write_bytes(data)
        s = clshade.load_scene(_write(tmp_path, SCENE.replace(b'mesh = "plane"',
                                                             f'mesh = "m.{ext}"'.encode())))
        assert s.objects[1].mesh.triangle_count == 80


def _write(d: Path, data: bytes) -> Path:
    p = d / "s.toml"
    p.write_bytes(data)
    return p


def test_a_hang_would_fail(tmp_path):
    """The whole CLI in a process of its own ends within a bound on a mutated scene."""
    p = _write(tmp_path, mutate(SCENE, [("insert", 40, 0, b"1e39")]))
    r = subprocess.run([sys.executable, "-m", "clshade", "render", str(p), "-o",
                        str(tmp_path / "o.png")], capture_output=True, text=True, timeout=120)
    assert r.returncode in (0, 2) and "Traceback" not in r.stderr
