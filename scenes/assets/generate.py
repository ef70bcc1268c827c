"""Make the example assets beside this file, by code alone (no downloads):

- checker.png       a 64 x 64 two-tone checkerboard of 8-texel squares (sRGB)
- leaves.png        a 64 x 64 RGBA image of round leaves with transparent gaps (an alpha mask)
- still_life.glb    a glTF scene of several materials: a floor with checker.png repeated 4
                    times, a red plastic box, a gold sphere (metallic 0.85), a torus with vertex
                    colours (COLOR_0), and a screen of leaves.png cut out by alphaMode MASK

    python scenes/assets/generate.py       # rewrites the three files

The files are committed; tests/test_assets_example.py checks that this script still makes
the same meshes, materials and images.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def checker(n: int = 64, check: int = 8) -> np.ndarray:
    a = ((np.indices((n, n)) // check).sum(0) % 2).astype(bool)
    light, dark = np.array([222, 206, 170], np.uint8), np.array([92, 64, 48], np.uint8)
    return np.where(a[..., None], light, dark)


def leaves(n: int = 64) -> np.ndarray:
    """Green discs on a 4 x 4 grid, alpha 255 inside and 0 between them."""
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n * 4
    d = np.hypot(x % 1 - 0.5, y % 1 - 0.5)
    shade = (120 + 100 * (1 - d / 0.5)).clip(0, 255).astype(np.uint8)
    rgba = np.zeros((n, n, 4), np.uint8)
    rgba[..., 0], rgba[..., 1], rgba[..., 2] = shade // 4, shade, shade // 5
    rgba[..., 3] = np.where(d < 0.42, 255, 0).astype(np.uint8)
    return rgba


def _pbr(name, base, metallic=0.0, roughness=0.6, texture=None, mask=False):
    from trimesh.visual.material import PBRMaterial

    kw = {"alphaMode": "MASK", "alphaCutoff": 0.5} if mask else {}
    return PBRMaterial(name=name, baseColorFactor=base, metallicFactor=metallic,
                       roughnessFactor=roughness, baseColorTexture=texture, **kw)


def still_life():
    """The trimesh.Scene of still_life.glb."""
    import trimesh
    from PIL import Image

    from clshade.scene.meshes import plane, torus

    scene = trimesh.Scene()
    floor = plane(8.0)
    fm = trimesh.Trimesh(floor.positions, floor.faces, vertex_normals=floor.normals,
                         process=False)
    fm.visual = trimesh.visual.TextureVisuals(
        uv=floor.uvs * 4.0, material=_pbr("floor", [1.0, 1.0, 1.0, 1.0],
                                          texture=Image.fromarray(checker())))
    scene.add_geometry(fm, node_name="floor", geom_name="floor")

    box = trimesh.creation.box((1.0, 1.0, 1.0))
    box.visual = trimesh.visual.TextureVisuals(material=_pbr("red plastic",
                                                             [0.8, 0.08, 0.05, 1.0], 0.0, 0.35))
    scene.add_geometry(box, node_name="box", geom_name="box",
                       transform=trimesh.transformations.translation_matrix([-1.4, 0.5, 0.3]))

    ball = trimesh.creation.icosphere(4, 0.6)
    ball.visual = trimesh.visual.TextureVisuals(material=_pbr("gold", [1.0, 0.77, 0.34, 1.0],
                                                              0.85, 0.3))
    scene.add_geometry(ball, node_name="ball", geom_name="ball",
                       transform=trimesh.transformations.translation_matrix([0.2, 0.6, 0.9]))

    t = torus(0.55, 0.2, 48, 24)
    height = (t.positions[:, 1] - t.positions[:, 1].min()) / np.ptp(t.positions[:, 1])
    angle = np.arctan2(t.positions[:, 0], t.positions[:, 2]) / (2 * np.pi) + 0.5
    turn = 2 * np.pi * angle  # hues around the ring, without a seam; lighter upwards
    rgb = np.stack([0.5 + 0.5 * np.cos(turn), 0.5 + 0.5 * np.cos(turn - 2.1),
                    0.5 + 0.5 * np.cos(turn + 2.1)], -1) * (0.6 + 0.4 * height[:, None])
    colours = np.concatenate([(rgb * 255).round(), np.full((len(rgb), 1), 255)], -1)
    tm = trimesh.Trimesh(t.positions, t.faces, vertex_normals=t.normals, process=False,
                         vertex_colors=colours.astype(np.uint8))
    scene.add_geometry(tm, node_name="torus", geom_name="torus",
                       transform=trimesh.transformations.translation_matrix([1.5, 0.2, 0.2]))

    screen = plane((2.4, 1.6))
    sm = trimesh.Trimesh(screen.positions, screen.faces, vertex_normals=screen.normals,
                         process=False)
    sm.visual = trimesh.visual.TextureVisuals(
        uv=screen.uvs * [3.0, 2.0], material=_pbr("leaves", [1.0, 1.0, 1.0, 1.0],
                                                  texture=Image.fromarray(leaves(), "RGBA"),
                                                  mask=True))
    stand = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    stand[:3, 3] = [0.0, 0.8, -1.5]
    scene.add_geometry(sm, node_name="leaves", geom_name="leaves", transform=stand)
    return scene


def write(folder: Path = HERE) -> list[Path]:
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    out = [folder / "checker.png", folder / "leaves.png", folder / "still_life.glb"]
    Image.fromarray(checker()).save(out[0])
    Image.fromarray(leaves(), "RGBA").save(out[1])
    still_life().export(out[2])
    return out


if __name__ == "__main__":
    for p in write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE):
        print(p)
