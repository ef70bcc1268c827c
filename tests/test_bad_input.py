"""Bad input: one clear line on stderr, exit 2, no traceback, no output file."""

import os
import subprocess
import sys

import numpy as np
import pytest

import clshade
import clshade.paths
from clshade.apps.cli import main

GOOD = """
[render]
width = 32
height = 24
[camera]
position = [0.0, 1.0, 4.0]
[[lights]]
type = "point"
position = [1.0, 3.0, 2.0]
[[objects]]
mesh = "sphere"
"""


def run_cli(capsys, *args):
    code = main([str(a) for a in args])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def write(tmp_path, text, name="scene.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


# (name, scene text with {GOOD} placeholders replaced, words the message must contain)
CASES = [
    ("wrong type", GOOD.replace("width = 32", 'width = "big"'), ["render.width", "integer"]),
    ("unknown light type", GOOD.replace('type = "point"', 'type = "sun"'),
     ["lights[0].type", "sun"]),
    ("missing mesh file", GOOD.replace('mesh = "sphere"', 'mesh = "nope.obj"'),
     ["objects[0].mesh", "no such mesh file"]),
    ("corrupt mesh file", GOOD.replace('mesh = "sphere"', 'mesh = "corrupt.glb"'),
     ["objects[0].mesh", "corrupt.glb"]),
    ("bad face index", GOOD.replace('mesh = "sphere"', 'mesh = "badface.obj"'),
     ["objects[0].mesh", "badface.obj", "cannot read it as a mesh"]),
    ("NaN", GOOD.replace("position = [1.0, 3.0, 2.0]", "position = [nan, 3.0, 2.0]"),
     ["lights[0].position[0]", "finite"]),
    ("infinity", GOOD.replace("[0.0, 1.0, 4.0]", "[0.0, inf, 4.0]"),
     ["camera.position[1]", "finite"]),
    ("zero-length direction", GOOD + '\n[[lights]]\ntype = "directional"\ndirection = [0, 0, 0]\n',
     ["lights[1].direction", "zero length"]),
    ("negative size", GOOD.replace("width = 32", "width = -5"), ["render.width", ">= 1"]),
    ("huge size", GOOD.replace("width = 32", "width = 100000"), ["render.width", "16384"]),
    ("inner cone > outer cone", GOOD + '\n[[lights]]\ntype = "spot"\ninner_cone = 40.0\n'
     "outer_cone = 30.0\n", ["lights[1].inner_cone", "wider"]),
    ("zero attenuation", GOOD.replace('type = "point"', 'type = "point"\nattenuation = [0, 0, 0]'),
     ["lights[0].attenuation"]),
    ("unknown key", GOOD.replace("width = 32", "widht = 32"), ["render.widht", "unknown key"]),
    ("unknown table", GOOD + "\n[lighting]\nx = 1\n", ["lighting", "unknown table"]),
    ("not TOML", "[render\nwidth = ", ["not valid TOML"]),
    ("camera looks nowhere", GOOD.replace("[0.0, 1.0, 4.0]", "[0.0, 0.0, 0.0]"),
     ["camera.target"]),
    ("unknown primitive", GOOD.replace('mesh = "sphere"', 'mesh = { type = "teapot" }'),
     ["objects[0].mesh", "teapot"]),
    ("bad tessellation",
     GOOD.replace('mesh = "sphere"', 'mesh = { type = "sphere", segments = 1 }'),
     ["objects[0].mesh.segments"]),
    ("zero scale", GOOD.replace('mesh = "sphere"', 'mesh = "sphere"\nscale = 0'),
     ["objects[0].scale"]),
    ("negative colour", GOOD.replace('type = "point"', 'type = "point"\ndiffuse = [1, -1, 1]'),
     ["lights[0].diffuse[1]"]),
    ("unknown shading", GOOD.replace("width = 32", 'width = 32\nshading = "toon"'),
     ["render.shading", "toon"]),
    ("zero shadow map", GOOD.replace("width = 32", "width = 32\nshadow_map_size = 0"),
     ["render.shadow_map_size", "4 to"]),
    ("huge shadow map", GOOD.replace("width = 32", "width = 32\nshadow_map_size = 100000"),
     ["render.shadow_map_size", "100000"]),
    ("malformed shadow map size",
     GOOD.replace("width = 32", 'width = 32\nshadow_map_size = "12 by 9"'),
     ["render.shadow_map_size", "12 by 9"]),
    ("light's zero shadow map",
     GOOD.replace('type = "point"', 'type = "point"\nshadows = true\nshadow_map_size = "0x64"'),
     ["lights[0].shadow_map_size"]),
    ("negative shadow bias", GOOD.replace('type = "point"', 'type = "point"\nshadow_bias = -1'),
     ["lights[0].shadow_bias", ">= 0"]),
    ("negative slope bias",
     GOOD.replace('type = "point"', 'type = "point"\nshadow_slope_bias = -0.5'),
     ["lights[0].shadow_slope_bias"]),
    ("NaN normal offset",
     GOOD.replace('type = "point"', 'type = "point"\nshadow_normal_offset = nan'),
     ["lights[0].shadow_normal_offset", "finite"]),
    ("shadows not a boolean", GOOD.replace('type = "point"', 'type = "point"\nshadows = "yes"'),
     ["lights[0].shadows"]),
    ("unknown shadow filter",
     GOOD.replace("width = 32", 'width = 32\nshadow_filter = "gaussian"'),
     ["render.shadow_filter", "gaussian"]),
    ("PCF K = 0", GOOD.replace("width = 32", 'width = 32\nshadow_filter = "pcf:0"'),
     ["render.shadow_filter", "pcf:0"]),
    ("PCF K = 17", GOOD.replace("width = 32", 'width = 32\nshadow_filter = "pcf:17"'),
     ["render.shadow_filter", "pcf:17"]),
    ("negative light size", GOOD.replace('type = "point"', 'type = "point"\nlight_size = -1'),
     ["lights[0].light_size"]),
    ("negative motion-blur samples", GOOD.replace("width = 32", "width = 32\nmotion_blur = -4"),
     ["render.motion_blur", ">= 0"]),
    ("too many motion-blur samples",
     GOOD.replace("width = 32", "width = 32\nmotion_blur = 100000"), ["render.motion_blur"]),
    ("shutter above 1", GOOD.replace("width = 32", "width = 32\nshutter = 1.5"),
     ["render.shutter", "<= 1"]),
    ("negative shutter", GOOD.replace("width = 32", "width = 32\nshutter = -0.1"),
     ["render.shutter"]),
    ("zero fps", GOOD.replace("width = 32", "width = 32\nfps = 0"), ["render.fps", "> 0"]),
    ("unknown blur method",
     GOOD.replace("width = 32", 'width = 32\nmotion_blur_method = "smear"'),
     ["render.motion_blur_method", "smear"]),
    ("NaN time", GOOD.replace("width = 32", "width = 32\ntime = nan"),
     ["render.time", "finite"]),
    ("unknown motion key", GOOD + "\n[objects.motion]\nspeed = [1, 0, 0]\n",
     ["objects[0].motion.speed", "unknown key"]),
    ("NaN velocity", GOOD + "\n[objects.motion]\nvelocity = [nan, 0, 0]\n",
     ["objects[0].motion.velocity[0]", "finite"]),
    ("keyframe times out of order",
     GOOD + "\n[[objects.motion.path]]\ntime = 1.0\ntranslate = [0, 0, 0]\n"
     "[[objects.motion.path]]\ntime = 0.5\ntranslate = [1, 0, 0]\n",
     ["objects[0].motion.path[1].time", "increase"]),
    ("keyframe without time", GOOD + "\n[[objects.motion.path]]\ntranslate = [0, 0, 0]\n",
     ["objects[0].motion.path[0].time", "missing"]),
    ("camera spin", GOOD.replace("[0.0, 1.0, 4.0]", "[0.0, 1.0, 4.0]\n[camera.motion]\n"
                                 "spin = [0, 90, 0]"), ["camera.motion.spin"]),
    ("camera keyframe translate",
     GOOD.replace("[0.0, 1.0, 4.0]", "[0.0, 1.0, 4.0]\n[[camera.motion.path]]\ntime = 0\n"
                  "translate = [1, 0, 0]"), ["camera.motion.path[0].translate"]),
]


@pytest.mark.parametrize("name,text,words", CASES, ids=[c[0] for c in CASES])
def test_malformed_scene(tmp_path, capsys, name, text, words):
    (tmp_path / "corrupt.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage" * 3)
    (tmp_path / "badface.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    scene = write(tmp_path, text)
    out = tmp_path / "out.png"
    code, _, err = run_cli(capsys, "render", scene, "-o", out)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert str(scene) in err or name == "missing scene"
    for w in words:
        assert w in err, f"{w!r} not in {err!r}"
    assert not out.exists()
    assert list(tmp_path.glob(".out.png*")) == []  # no temporary left behind


OPTION_CASES = [
    (["--size", "0x10"], "--size"),
    (["--size", "12"], "--size"),
    (["--size", "20000x10"], "--size"),
    (["--supersample", "0"], "--supersample"),
    (["--supersample", "99"], "--supersample"),
    (["--shading", "toon"], "--shading"),
    (["--device", "no-such-device"], "no-such-device"),
    (["--device", "57"], "device 57"),
    (["--shadow-filter", "pcf:99"], "--shadow-filter"),
    (["--shadow-filter", "blurry"], "--shadow-filter"),
    (["--shadow-map-size", "0"], "--shadow-map-size"),
    (["--shadow-map-size", "64xx64"], "--shadow-map-size"),
    (["--motion-blur", "-1"], "--motion-blur"),
    (["--motion-blur-reference", "0"], "--motion-blur-reference"),
    (["--motion-blur-reference", "8", "--motion-blur", "8"], "--motion-blur-reference"),
    (["--shutter", "2"], "--shutter"),
    (["--fps", "0"], "--fps"),
    (["--fps", "-30"], "--fps"),
    (["--motion-blur-method", "smear"], "--motion-blur-method"),
    (["--frames", "5"], "--frames"),
    (["--frames", "9:3"], "--frames"),
    (["--frames", "a:b"], "--frames"),
    (["--frames", "1:2", "--time", "0.5"], "--time"),
]


@pytest.mark.parametrize("args,word", OPTION_CASES, ids=[" ".join(c[0]) for c in OPTION_CASES])
def test_nonsense_option(tmp_path, capsys, args, word):
    scene = write(tmp_path, GOOD)
    out = tmp_path / "out.png"
    exits = args[0] in ("--shading", "--motion-blur-method")  # argparse choices
    with pytest.raises(SystemExit) if exits else _nothing():
        code, _, err = run_cli(capsys, "render", scene, "-o", out, *args)
    if exits:
        err = capsys.readouterr().err
    else:
        assert code == 2
    assert len(err.strip().splitlines()) == 1 and word in err, err
    assert not out.exists()
    assert not list(tmp_path.glob("out_*.png"))


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def test_failed_render_leaves_existing_output_untouched(tmp_path, capsys):
    out = tmp_path / "out.png"
    out.write_bytes(b"precious")
    scene = write(tmp_path, GOOD.replace('type = "point"', 'type = "sun"'))
    code, _, _ = run_cli(capsys, "render", scene, "-o", out)
    assert code == 2 and out.read_bytes() == b"precious"


def test_missing_scene_file_and_bad_output(tmp_path, capsys):
    code, _, err = run_cli(capsys, "render", tmp_path / "nope.toml", "-o", tmp_path / "o.png")
    assert code == 2 and "nope.toml" in err
    scene = write(tmp_path, GOOD)
    for out, word in ((tmp_path / "o.gif2", "unsupported image type"),
                      (tmp_path / "no" / "o.png", "does not exist")):
        code, _, err = run_cli(capsys, "render", scene, "-o", out)
        assert code == 2 and word in err and len(err.strip().splitlines()) == 1


def test_a_size_the_device_cannot_hold(renderer):
    scene = clshade.load_scene(clshade.paths.scene_dir() / "demo.toml")
    budget = renderer.memory_budget
    renderer.memory_budget = 10 * 2**20
    try:
        with pytest.raises(clshade.DeviceError, match="more than this device's budget"):
            renderer.render(scene, width=1920, height=1080)
    finally:
        renderer.memory_budget = budget


def test_python_api_rejects_bad_values_with_the_field_named():
    with pytest.raises(clshade.SceneError, match="inner_cone"):
        clshade.Light(type="spot", inner_cone=50, outer_cone=40)
    with pytest.raises(clshade.SceneError, match="direction"):
        clshade.Light(type="directional", direction=(0, 0, 0))
    with pytest.raises(clshade.SceneError, match="far"):
        clshade.Camera(near=1.0, far=0.5)
    with pytest.raises(clshade.SceneError, match="positions contain NaN"):
        clshade.Mesh(np.array([[np.nan, 0, 0]] * 3), np.zeros((3, 3)), [[0, 1, 2]])


def _subprocess(args, **env):
    e = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), **env)
    return subprocess.run([sys.executable, "-m", "clshade", *args], capture_output=True,
                          text=True, env=e, timeout=300)


def test_cli_exit_codes_in_a_real_process(tmp_path):
    bad = write(tmp_path, GOOD.replace('type = "point"', 'type = "sun"'))
    r = _subprocess(["render", str(bad), "-o", str(tmp_path / "o.png")])
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr


def test_no_opencl_platform_says_what_to_install(tmp_path):
    none = str(tmp_path / "none")  # (ocl-icd's and Khronos' loaders each read their own)
    r = _subprocess(["info"], OCL_ICD_VENDORS=none, OPENCL_VENDOR_PATH=none,
                    OCL_ICD_FILENAMES=none)
    assert r.returncode == 2, r.stderr
    assert "no OpenCL platform" in r.stderr and "pocl-opencl-icd" in r.stderr
    assert "pocl-binary-distribution" in r.stderr and len(r.stderr.strip().splitlines()) == 1
