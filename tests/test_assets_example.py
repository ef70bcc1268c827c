"""The example assets in scenes/assets: made by their script, and rendered as the file says."""

import importlib.util

import numpy as np

import clshade
from clshade.paths import scene_dir


def _generator():
    spec = importlib.util.spec_from_file_location("generate", scene_dir() / "assets" /
                                                  "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_committed_assets_are_what_the_script_makes(tmp_path):
    from PIL import Image

    made = _generator().write(tmp_path)
    for path in made[:2]:  # the images, pixel for pixel
        assert np.array_equal(np.asarray(Image.open(path)),
                              np.asarray(Image.open(scene_dir() / "assets" / path.name)))
    ours = clshade.load_mesh_groups(made[2])
    kept = clshade.load_mesh_groups(scene_dir() / "assets" / "still_life.glb")
    assert [m.name for m, _ in ours] == [m.name for m, _ in kept]
    for (a, fa), (b, fb) in zip(ours, kept, strict=True):
        assert np.array_equal(a.positions, b.positions) and np.array_equal(a.faces, b.faces)
        assert (a.uvs is None) == (b.uvs is None) and (a.colors is None) == (b.colors is None)
        assert {k: v for k, v in (fa or {}).items() if "texture" not in k} == \
            {k: v for k, v in (fb or {}).items() if "texture" not in k}


def test_the_still_life_has_its_materials_textures_colours_and_mask(renderer):
    s = clshade.load_scene("still_life")
    names = {o.name.split("[")[-1].rstrip("]"): o for o in s.objects}
    assert {"floor", "leaves", "red plastic", "gold"} <= set(names)
    assert names["floor"].material.texture is not None
    assert names["leaves"].material.alpha_cutoff == 0.5
    assert any(o.mesh.colors is not None for o in s.objects)
    frame = renderer.render_frame(s, width=160, height=90, want_gbuffer=True)
    leaves = [i for i, o in enumerate(s.objects) if o is names["leaves"]][0]
    seen = (frame.gbuffer.object == leaves).mean()
    # without the mask the screen covers its whole rectangle; with it, only the discs
    solid = clshade.Scene(**{**{f: getattr(s, f) for f in ("render", "camera", "ambient",
                                                           "lights")},
                             "objects": [o if o is not names["leaves"] else clshade.Object(
                                 mesh=o.mesh, translate=o.translate, rotate=o.rotate,
                                 scale=o.scale) for o in s.objects]})
    whole = (renderer.render_frame(solid, width=160, height=90, want_gbuffer=True)
             .gbuffer.object == leaves).mean()
    assert 0.3 * whole < seen < 0.8 * whole, (seen, whole)
    red = frame.image[frame.gbuffer.object == [i for i, o in enumerate(s.objects)
                                               if o is names["red plastic"]][0]]
    assert red[:, 0].mean() > 2 * red[:, 1].mean()  # the box is red
