"""Motion blur: time in the scene, velocities against analytic projection, the blur methods
against the sub-frame reference, and the invariants (nothing moving -> nothing blurred)."""

import dataclasses

import numpy as np
import pytest
import reference as ref

import clshade
from clshade.scene import Exposure
from clshade.scene import scene_from_dict

W, H = 200, 120
BLUR_STAGES = {"velocity", "tiles", "blur", "average"}
LIGHT = clshade.Light(type="directional", direction=(0.3, -1.0, -0.4), shadows=False)
GROUND_MAT = clshade.Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.3, 0.6, 0.3),
                              specular=(0.1, 0.1, 0.1))
BALL_MAT = clshade.Material(ambient=(0.3, 0.05, 0.05), diffuse=(0.9, 0.2, 0.1),
                            specular=(0.8, 0.8, 0.8), shininess=40.0)


def checker_ground():
    """A ground of alternating tiles, so camera motion has texture to smear."""
    objs = []
    for i in range(-6, 7):
        for j in range(-6, 3):
            if (i + j) % 2 == 0:
                objs.append(clshade.Object(mesh=clshade.plane(size=1.0), translate=(i, 0.0, j),
                                           material=GROUND_MAT))
    return objs


def ball_scene(ball_velocity=(0.0, 0.0, 0.0), camera_velocity=(0.0, 0.0, 0.0), **render):
    settings = dict(width=W, height=H, background=(0.1, 0.1, 0.15), fps=30.0, shutter=0.5)
    settings.update(render)
    cam_motion = clshade.Motion(velocity=camera_velocity) if any(camera_velocity) else None
    ball_motion = clshade.Motion(velocity=ball_velocity) if any(ball_velocity) else None
    return clshade.Scene(
        render=clshade.RenderSettings(**settings),
        camera=clshade.Camera(position=(0.0, 3.0, 6.0), target=(0.0, 0.5, 0.0),
                              motion=cam_motion),
        ambient=(0.3, 0.3, 0.3), lights=[LIGHT],
        objects=checker_ground() + [clshade.Object(
            mesh=clshade.sphere(radius=0.6), translate=(0.0, 0.6, 0.0), material=BALL_MAT,
            motion=ball_motion, name="ball")])


def psnr(a, b):
    mse = np.mean((np.asarray(a, float) - np.asarray(b, float)) ** 2)
    return 10 * np.log10(1.0 / max(mse, 1e-12))


def names(renderer):
    return {s.name for s in renderer.stages}


# ------------------------------------------------------------------ only when called for

def test_nothing_moving_means_nothing_blurred(renderer):
    still = ball_scene(motion_blur=16)
    blurred = renderer.render(still)
    assert not names(renderer) & BLUR_STAGES
    assert np.array_equal(blurred, renderer.render(still, motion_blur=0))
    # something moves, but no samples, or a shutter that never opens
    moving = ball_scene(ball_velocity=(30.0, 0.0, 0.0), motion_blur=16)
    for overrides in ({"motion_blur": 0}, {"shutter": 0.0}):
        renderer.render(moving, **overrides)
        assert not names(renderer) & BLUR_STAGES, overrides
    # the thesis's method sees the camera only: with a still camera it has nothing to do
    renderer.render(moving, motion_blur_method="camera")
    assert not names(renderer) & BLUR_STAGES
    renderer.render(moving)
    assert {"velocity", "tiles", "blur"} <= names(renderer)
    renderer.render(ball_scene(camera_velocity=(3.0, 0.0, 0.0), motion_blur=8))
    assert "blur" in names(renderer) and "velocity" not in names(renderer)


def test_time_places_objects_and_camera(renderer):
    t = 0.35
    spin = clshade.Motion(velocity=(1.0, 0.0, -0.5), spin=(0.0, 90.0, 30.0))
    cube = clshade.Object(mesh=clshade.cube(), translate=(0.0, 0.7, 0.0), rotate=(10, 0, 0),
                          material=BALL_MAT, motion=spin)
    cam = clshade.Camera(position=(0.0, 3.0, 6.0), target=(0.0, 0.5, 0.0),
                         motion=clshade.Motion(velocity=(0.5, 0.2, 0.0)))
    scene = clshade.Scene(render=clshade.RenderSettings(width=96, height=64), camera=cam,
                          lights=[LIGHT], objects=[cube])
    moved = clshade.Scene(
        render=scene.render, lights=[LIGHT],
        camera=clshade.Camera(position=(0.5 * t, 3.0 + 0.2 * t, 6.0),
                              target=(0.5 * t, 0.5 + 0.2 * t, 0.0)),
        objects=[clshade.Object(mesh=cube.mesh, material=BALL_MAT,
                                translate=(t, 0.7, -0.5 * t), rotate=(10, 90 * t, 30 * t))])
    assert np.array_equal(renderer.render(scene, time=t), renderer.render(moved))
    assert not np.array_equal(renderer.render(scene, time=t), renderer.render(scene))


def test_keyframes_interpolate_and_hold():
    m = clshade.Motion(path=[{"time": 0.0, "translate": [0, 0, 0]},
                             {"time": 2.0, "translate": [4, 2, 0], "rotate": [0, 90, 0]}])
    o = clshade.Object(mesh=clshade.cube(), translate=(9, 9, 9), motion=m)
    assert np.allclose(o.at(0.5).translate, (1.0, 0.5, 0.0))
    assert np.allclose(o.at(-1.0).translate, (0, 0, 0))
    assert np.allclose(o.at(5.0).translate, (4, 2, 0))
    assert np.allclose(o.at(1.0).rotate, (0, 90, 0))  # one rotate key: held throughout
    cam = clshade.Camera(motion=clshade.Motion(path=[
        clshade.Keyframe(0.0, position=(0, 2, 6)), clshade.Keyframe(1.0, position=(2, 2, 6))]))
    assert np.allclose(cam.at(0.25).position, (0.5, 2, 6))
    assert np.allclose(cam.at(0.25).target, (0, 0, 0))


def test_scene_file_motion_keys(root):
    scene = clshade.load_scene(root / "scenes" / "motion.toml")
    assert scene.animated and scene.render.motion_blur == 16
    assert scene.camera.motion.velocity == (4.0, 0.0, 0.0)
    ball = next(o for o in scene.objects if o.name == "ball")
    assert ball.motion.velocity == (-12.0, 0.0, 0.0)
    assert scene.render.exposure == Exposure(-0.5 / 30.0, 0.0)
    d = {"render": {"time": 1.0, "shutter": 0.25, "fps": 24.0},
         "objects": [{"mesh": "cube", "motion": {"path": [
             {"time": 0.0, "translate": [0, 0, 0]}, {"time": 1.0, "translate": [1, 0, 0]}]}}]}
    s = scene_from_dict(d)
    assert s.render.exposure.start == pytest.approx(1.0 - 0.25 / 24.0)
    assert s.at(0.5).objects[0].translate == (0.5, 0.0, 0.0)


# ------------------------------------------------------------------ the velocity buffer

def to_samples(m, world, w, h):
    p = np.c_[world, np.ones(len(world))] @ m.T
    return np.c_[(p[:, 0] / p[:, 3] * 0.5 + 0.5) * w, (0.5 - p[:, 1] / p[:, 3] * 0.5) * h]


def analytic_velocity(scene, gb, t, moving_velocity, ids):
    """Each visible sample's world point at t, carried back along its object's velocity to
    the start of the exposure, both ends projected with the camera of their own time."""
    st = dataclasses.replace(scene.render, time=t)
    ex = st.exposure
    a, e = scene.at(ex.start), scene.at(ex.end)
    proj = scene.camera.projection(W / H)
    mask = np.isin(gb.object, ids)
    eye = gb.position[mask].astype(float)
    inv_view = np.linalg.inv(e.camera.view())
    world = (np.c_[eye, np.ones(len(eye))] @ inv_view.T)[:, :3]
    start = world - np.asarray(moving_velocity) * ex.length
    va = to_samples(proj @ a.camera.view(), start, W, H)
    ve = to_samples(proj @ e.camera.view(), world, W, H)
    return mask, ve - va


def velocity_frame(renderer, scene, t):
    f = renderer.render_frame(scene, want_gbuffer=True, want_velocity=True, time=t,
                              motion_blur=0)
    return f.gbuffer


def test_velocity_of_a_translating_object_matches_projection(renderer):
    vel = (24.0, 6.0, -9.0)
    scene = ball_scene(ball_velocity=vel)
    t = 0.02
    gb = velocity_frame(renderer, scene, t)
    ball = len(scene.objects) - 1
    mask, want = analytic_velocity(scene, gb, t, vel, [ball])
    assert mask.sum() > 400
    got = gb.velocity[mask]
    assert np.abs(got - want).max() < 0.02, np.abs(got - want).max()
    assert np.linalg.norm(want, axis=1).mean() > 5.0  # a real motion, several samples long
    # everything else is still: exactly or almost exactly zero (the camera does not move)
    assert np.abs(gb.velocity[~mask]).max() < 1e-3
    assert np.array_equal(gb.velocity, renderer.velocity(scene, time=t))


def test_velocity_of_a_moving_camera(renderer):
    cam_v = (3.0, 1.0, -2.0)
    scene = ball_scene(camera_velocity=cam_v)
    t = 0.05
    gb = velocity_frame(renderer, scene, t)
    ids = list(range(len(scene.objects)))
    mask, want = analytic_velocity(scene, gb, t, (0.0, 0.0, 0.0), ids)
    assert np.abs(gb.velocity[mask] - want).max() < 0.02
    # the sky: the far plane along each sample's ray at the end, seen from the start
    ex = dataclasses.replace(scene.render, time=t).exposure
    proj = scene.camera.projection(W / H)
    vp_a = proj @ scene.at(ex.start).camera.view()
    vp_e = proj @ scene.at(ex.end).camera.view()
    ys, xs = np.nonzero(~mask)
    ndc = np.c_[(xs + 0.5) / W * 2 - 1, 1 - (ys + 0.5) / H * 2, np.zeros_like(xs),
                np.ones_like(xs)]
    far = ndc @ np.linalg.inv(vp_e).T
    far = far[:, :3] / far[:, 3:]
    want_sky = to_samples(vp_e, far, W, H) - to_samples(vp_a, far, W, H)
    assert len(ys) > 1000
    assert np.abs(gb.velocity[~mask] - want_sky).max() < 0.05


@pytest.mark.parametrize("case", ["huge", "behind camera", "whip pan"])
def test_velocities_stay_finite_and_clamped(renderer, case):
    if case == "huge":
        scene = ball_scene(ball_velocity=(1e6, -3e5, 2e6), motion_blur=16)
    elif case == "behind camera":
        # at the end of the exposure the ball is in front; at its start it was behind
        # the camera (z = 6): its start point has w < 0 and no screen position
        scene = ball_scene(ball_velocity=(0.0, 0.0, -360.0), motion_blur=16)
        scene = dataclasses.replace(scene, objects=scene.objects[:-1] + (dataclasses.replace(
            scene.objects[-1], translate=(0.0, 2.0, 4.0)),))
    else:  # the camera turns 90 degrees within the exposure: the far plane races
        path = clshade.Motion(path=[clshade.Keyframe(-1 / 60, target=(-20.0, 0.5, 6.0)),
                                    clshade.Keyframe(0.0, target=(0.0, 0.5, 0.0))])
        scene = dataclasses.replace(ball_scene(motion_blur=16), camera=dataclasses.replace(
            ball_scene().camera, motion=path))
    vmax = 2 * max(W, H)
    vel = renderer.velocity(scene)
    assert np.isfinite(vel).all()
    assert np.linalg.norm(vel, axis=-1).max() <= vmax * (1 + 1e-5)
    assert np.linalg.norm(vel, axis=-1).max() > 20.0  # it did register as fast
    for method in ("velocity", "camera"):
        img = renderer.render_float(scene, motion_blur_method=method)
        assert np.isfinite(img).all() and img.min() >= 0.0 and img.max() <= 1.0, method


# ------------------------------------------------------------------ against the reference

@pytest.fixture(scope="module")
def object_moving(renderer):
    scene = ball_scene(ball_velocity=(30.0, 0.0, 0.0), motion_blur=16)
    ref = renderer.render_float(scene, motion_blur=64, motion_blur_method="reference")
    return scene, ref


def swept_mask(renderer, scene, n=33, grow=2):
    """Samples the ball covers at any time in the exposure, grown by ``grow`` pixels."""
    ex = scene.render.exposure
    ball = len(scene.objects) - 1
    m = np.zeros((H, W), bool)
    for t in np.linspace(ex.start, ex.end, n):
        m |= renderer.gbuffer(scene.at(t), motion_blur=0).object == ball
    return ref.grow(m, grow)


def test_moving_object_velocity_method_beats_the_thesis(renderer, object_moving):
    scene, ref = object_moving
    vel = renderer.render_float(scene, motion_blur_method="velocity")
    cam = renderer.render_float(scene, motion_blur_method="camera")
    none = renderer.render_float(scene, motion_blur=0)
    p_vel, p_cam, p_none = psnr(vel, ref), psnr(cam, ref), psnr(none, ref)
    print(f"object moving: velocity {p_vel:.2f} dB, camera {p_cam:.2f}, none {p_none:.2f}")
    assert p_vel > p_cam + 5.0
    assert p_vel > 40.0
    # the static background stays sharp: outside the ball's sweep the error is nil
    bg = ~swept_mask(renderer, scene)
    assert bg.mean() > 0.7
    assert np.abs(vel - ref)[bg].max() < 2e-3
    # inside the sweep the blurred image is close to the reference
    assert np.abs(vel - ref)[~bg].mean() < 0.02
    assert np.array_equal(renderer.render(scene), renderer.render(scene))  # deterministic


def test_camera_pan_both_methods_close_to_reference(renderer):
    scene = ball_scene(camera_velocity=(6.0, 0.0, 0.0), motion_blur=16)
    ref = renderer.render_float(scene, motion_blur=48, motion_blur_method="reference")
    vel = renderer.render_float(scene, motion_blur_method="velocity")
    cam = renderer.render_float(scene, motion_blur_method="camera")
    none = renderer.render_float(scene, motion_blur=0)
    p = {k: psnr(x, ref) for k, x in (("velocity", vel), ("camera", cam), ("none", none))}
    print("camera pan:", ", ".join(f"{k} {x:.2f} dB" for k, x in p.items()))
    assert p["camera"] > p["none"] + 4.0
    assert p["velocity"] > p["none"] + 4.0
    assert abs(p["camera"] - p["velocity"]) < 3.0


def test_reference_is_the_mean_of_sub_frames(renderer):
    scene = ball_scene(ball_velocity=(20.0, 0.0, 0.0), camera_velocity=(2.0, 0.0, 0.0),
                       time=0.1, srgb=True)
    n = 5
    ref = renderer.render_float(scene, motion_blur=n, motion_blur_method="reference",
                                srgb=False)
    assert [s.name for s in renderer.stages][-2:] == ["resolve", "average"]  # each sub-frame, then
    ex = dataclasses.replace(scene.render, time=0.1).exposure
    times = ex.start + (np.arange(n) + 0.5) / n * ex.length
    subs = [renderer.render_float(scene.at(t), srgb=False) for t in times]
    assert np.allclose(ref, np.mean(subs, axis=0), atol=1e-6)
    srgb = renderer.render(scene, motion_blur=n, motion_blur_method="reference")
    lin = np.mean(subs, axis=0)
    enc = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    assert np.abs(srgb.astype(int) - np.rint(enc * 255)).max() <= 1


@pytest.mark.parametrize("srgb", [False, True])
def test_the_blur_with_the_resolve_fused_in_gives_the_resolves_bytes(renderer, root, srgb):
    """At one sample a pixel, a frame that reads its 8-bit image alone has the velocity
    blur write it (reconstruct's RESOLVE_U8): the bytes of the blur, then the resolve (what
    a frame that also reads the float image runs); supersampled, the resolve stays."""
    s = clshade.load_scene(root / "scenes" / "motion.toml")
    kw = dict(width=161, height=67, motion_blur=8, srgb=srgb)
    fused = renderer.render(s, **kw)
    names = [p.name for p in renderer.stages]
    blur = next(p for p in renderer.stages if p.name == "blur")
    assert "resolve" not in names and blur.defines.get("RESOLVE_U8") == 1
    assert "resolved into the 8-bit image" in blur.detail
    f = renderer.render_frame(s, **kw)  # (the float image too: blur, then resolve)
    assert "resolve" in [p.name for p in f.stages]
    assert np.array_equal(fused, f.image) and fused.std() > 5
    renderer.render(s, **kw, supersample=2)
    assert "resolve" in [p.name for p in renderer.stages]


def test_the_camera_blur_with_the_resolve_fused_in_gives_the_resolves_bytes(renderer, root):
    """The thesis's camera blur takes the resolve in the same way (camera_blur's
    RESOLVE_U8), banded or not."""
    import clshade.scene.animation as anim

    s = clshade.load_scene(root / "scenes" / "demo.toml")
    s = dataclasses.replace(s, camera=dataclasses.replace(
        s.camera, motion=anim.Motion(velocity=(1.0, 0.0, 0.0))))
    kw = dict(width=160, height=90, motion_blur=8, motion_blur_method="camera", srgb=True,
              supersample=1)
    fused = renderer.render(s, **kw)
    blur = next(p for p in renderer.stages if p.name == "blur")
    assert blur.defines.get("RESOLVE_U8") == 1 and blur.entry == ("camera_blur",)
    assert "resolve" not in [p.name for p in renderer.stages]
    assert np.array_equal(fused, renderer.render_frame(s, **kw).image) and fused.std() > 5
