"""What texture filtering buys and what texturing costs, timed by pytest-benchmark:

    pytest bench/test_textures.py --benchmark-json=bench/results/NAME.json

- test_texture_filter: a checkered plane at a grazing angle per filter mode, its RMS error
  against the texture integrated over each pixel in numpy (bench/accuracy.py) in extra_info;
- test_texture_cost: the demo's objects at 1920x1080 with one shadowed spot, each object
  textured (base-colour map, trilinear) or not: the cost of the texture stage.
"""

import accuracy as acc
import pytest
from PIL import Image

import clshade

Q = acc.QUICK
FILTERS = ["nearest", "trilinear", "anisotropic:8"] if Q else [
    "nearest", "bilinear", "trilinear", "anisotropic:2", "anisotropic:4", "anisotropic:8",
    "anisotropic:16"]
SIZE = (128, 72) if Q else (256, 144)
COST_SIZE = (640, 360) if Q else (1920, 1080)


@pytest.fixture(scope="module")
def checker(tmp_path_factory):
    path = tmp_path_factory.mktemp("tex") / "checker.png"
    Image.fromarray(acc.checker_pixels()).save(path)
    return path


@pytest.mark.parametrize("filt", FILTERS)
def test_texture_filter(benchmark, renderer, checker, filt):
    scene = acc.texture_scene(checker, SIZE)
    img = renderer.render_float(scene, texture_filter=filt)
    benchmark(renderer.render_float, scene, texture_filter=filt)
    benchmark.extra_info.update(technique="texture filter", setting=filt,
                                error=acc.texture_errors(img, SIZE),
                                stages_ms={s.name: round(s.ms, 3) for s in renderer.stages})


def _demo(checker, textured: bool) -> clshade.Scene:
    s = clshade.load_scene("demo")
    objects = s.objects
    if textured:
        objects = [clshade.Object(**{**{f: getattr(o, f) for f in
                                        ("mesh", "translate", "rotate", "scale", "name",
                                         "cast_shadows", "receive_shadows", "motion")},
                                     "material": clshade.Material(
                                         **{**{k: getattr(o.material, k) for k in
                                               ("ambient", "diffuse", "specular", "emission",
                                                "shininess")},
                                            "texture": str(checker), "uv_scale": (4.0, 4.0)})})
                   for o in s.objects]
    return clshade.Scene(render=s.render, camera=s.camera, ambient=s.ambient, lights=s.lights,
                         objects=objects)


@pytest.mark.parametrize("textured", ["untextured", "textured"])
def test_texture_cost(benchmark, renderer, checker, textured):
    scene = _demo(checker, textured == "textured")
    kw = dict(width=COST_SIZE[0], height=COST_SIZE[1])
    renderer.render(scene, **kw)
    benchmark(renderer.render, scene, **kw)
    benchmark.extra_info.update(texture_cost=textured, size=f"{COST_SIZE[0]}x{COST_SIZE[1]}",
                                stages_ms={s.name: round(s.ms, 3) for s in renderer.stages})
