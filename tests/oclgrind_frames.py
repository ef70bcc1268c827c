"""Render small frames that run every kernel once, on whatever device CLSHADE_DEVICE names.

tests/test_oclgrind.py runs this under Oclgrind (a simulator that checks each memory access
and, with OCLGRIND_DATA_RACES=1, each pair of work-items) and fails on any report.  Prints the
kernel entry points that ran, one per line, after 'kernels:'.
"""

import dataclasses

import numpy as np

import clshade

W, H = 24, 16
MAT = clshade.Material(diffuse=(0.7, 0.6, 0.5), specular=(0.5, 0.5, 0.5), shininess=16.0)


def scene(segments=8, **render):
    settings = dict(width=W, height=H, shadow_map_size=16)
    settings.update(render)
    return clshade.Scene(
        render=clshade.RenderSettings(**settings),
        camera=clshade.Camera(position=(0.0, 2.0, 5.0), target=(0.0, 0.5, 0.0),
                              motion=clshade.Motion(velocity=(1.5, 0.0, 0.0))),
        lights=[
            clshade.Light(type="spot", position=(1.0, 4.0, 1.0), direction=(-0.2, -1.0, -0.2),
                          shadows=True),
            clshade.Light(type="point", position=(-2.0, 2.0, 1.0), shadows=True,
                          shadow_map_size=(8, 8)),
            clshade.Light(type="directional", direction=(0.3, -1.0, -0.4), shadows=True),
        ],
        objects=[
            clshade.Object(mesh=clshade.cube(), translate=(0.0, 0.5, 0.0), material=MAT,
                           motion=clshade.Motion(velocity=(20.0, 0.0, 0.0),
                                                 spin=(0.0, 90.0, 0.0))),
            clshade.Object(mesh=clshade.sphere(0.4, segments=segments, rings=segments // 2),
                           translate=(-1.0, 0.4, 0.5), material=MAT),
            clshade.Object(mesh=clshade.plane(size=6.0), material=MAT),
        ])


def textured(s):
    from PIL import Image

    from clshade.scene.textures import texture_from_image

    rng = np.random.default_rng(0)
    rgba = rng.integers(0, 256, (8, 6, 4), dtype=np.uint8)
    base = texture_from_image(Image.fromarray(rgba, "RGBA"), "base")
    grey = texture_from_image(Image.fromarray(rgba[..., :3].copy()), "grey", srgb=False)
    masked = clshade.Material(texture=base, alpha_cutoff=0.5, texture_wrap="mirror",
                              uv_scale=(3.0, 2.0))
    mapped = clshade.Material(texture=base, specular_texture=grey, emission_texture=grey,
                              emission=(0.2, 0.1, 0.0), texture_wrap="clamp")
    objs = list(s.objects)
    objs[2] = dataclasses.replace(objs[2], material=masked)
    objs[1] = dataclasses.replace(objs[1], material=mapped)
    return dataclasses.replace(s, objects=objs)


def main() -> None:
    r = clshade.Renderer()
    # (a CPU's prefetches ahead in shade_visible and build_gbuffer: surface.h, to the
    # launch's last work-item and no further)
    r.profile = dataclasses.replace(r.profile, prefetch_ahead=2)
    s = scene()
    r.render(s, shadow_filter="pcf:2", motion_blur=4)                  # velocity method
    r.render(s, shadow_filter="pcss:4", motion_blur=4, motion_blur_method="camera",
             supersample=2, srgb=True)
    r.render(s, shadow_filter="pcf:2", motion_blur=0, srgb=True)       # shade_visible
    r.render(s, shading="gouraud", shadow_filter="hard")
    r.render(s, shading="flat", shadow_filter="hard")
    # vertex colours tinting the materials (VERTEX_TINT), per pixel, per vertex and per face
    ball = s.objects[1].mesh
    tinted = dataclasses.replace(s, objects=[dataclasses.replace(s.objects[1], mesh=clshade.Mesh(
        ball.positions, ball.normals, ball.faces, "tinted",
        (ball.positions - ball.positions.min(0)) / np.ptp(ball.positions, 0)))])
    for mode in ("phong", "gouraud", "flat"):
        r.render(tinted, shading=mode, shadow_filter="hard")
    # textures: a base map with an alpha mask (view and shadow rasters), specular and
    # emission maps (shade_pixels_mapped), wrap modes, trilinear and anisotropic filtering
    r.render(textured(s), shadow_filter="hard")
    r.render(textured(s), shadow_filter="hard", texture_filter="anisotropic:4")
    # record slots given by the host's clip test (slot_offsets: the objects it proves need
    # no clipping uncounted, the others counted from an offset) at any triangle count
    r.profile = dataclasses.replace(r.profile, clip_test_min=0)
    r.render(s, shadow_filter="hard")
    # record slots counted exactly (the profile's setup_slots = 0: a pass too big to reserve
    # a slot a triangle) rather than one a triangle
    r.setup_slots = 0
    r.render(s, shadow_filter="hard")
    # a CPU's scalar lanes (shade_lanes, lighting_scalar.h): shade_pixels unshadowed,
    # shadowed by PCF's rows (a spot and a directional light), tinted; shade_visible
    # (the point light's cube unshadowed too: runs whose samples see different faces of it
    # go a sample at a time)
    r.profile = dataclasses.replace(r.profile, shade_lanes=8)
    no_cube = dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=lt.type != "point")
                                             for lt in s.lights])
    r.render(no_cube, shadow_filter="pcf:4", supersample=2)
    r.render(dataclasses.replace(tinted, lights=no_cube.lights), shadow_filter="hard",
             supersample=2)
    r.render(no_cube, shadow_filter="pcf:4", srgb=True)
    r.render(s, shadow_filter="pcf:4", supersample=2)  # the point light's cube in lanes
    r.render(dataclasses.replace(s, lights=[dataclasses.replace(lt, shadows=False)
                                            for lt in s.lights]), supersample=2)
    # a GPU's paths: prefix sums on the device (blocks of 16, so three levels run), binning
    # and fine raster split over several work-items per triangle and tile
    g = clshade.Renderer()
    # (and shadow maps rendered, then copied into the atlas: place_map)
    # (and small triangles by 64-bit atomics: raster_small.cl, the view and depth-only maps)
    # (boxes over one tile wide: their tiles split three ways, bin_count_wide and
    # bin_write_wide; over two tiles, spread over all their items by the same two;
    # launches over triangles in work-groups of 8, rounded up)
    g.profile = dataclasses.replace(g.profile, device_scan=True, scan_group=4, bin_split=3,
                                    bin_direct_tiles=1, bin_huge_tiles=2, item_group=8,
                                    raster_split=8, atlas_views=False, small_triangles=4,
                                    small_from_source=True,
                                    small_min_density=0.0)
    g.render(scene(segments=20), shadow_filter="pcf:2", motion_blur=4)
    # counted passes (device_counts): sized by the frame before, then too small (the capped
    # writes, the cleared lists and the frame rendered again)
    g.device_counts = True
    for room in (None, None, (2, 3)):
        for key in g.rasterizer.capacity if room else ():
            g.rasterizer.capacity[key] = room
        g.render(scene(segments=20), shadow_filter="pcf:2", motion_blur=4)
    # prefix sums in one launch each (scan_lookback: 64-bit atomics, blocks of 16 waiting on
    # those before)
    g.profile = dataclasses.replace(g.profile, scan_lookback=True)
    g.render(scene(segments=20), shadow_filter="pcf:2", motion_blur=4)
    print("device:", r.device_entry.label)
    print("kernels:")
    for entry in sorted(r.gpu.built_entries() | g.gpu.built_entries()):
        print(entry)


if __name__ == "__main__":
    main()
