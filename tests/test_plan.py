"""The plan printed is the plan run: for frames of every kind, Renderer.plan() lists the
passes the executor then runs, in the order their kernels were launched, each launching only
the kernels it names (or their documented variants) with the defines it prints."""

import dataclasses
from pathlib import Path

import pytest

import clshade
from clshade.frame.graph import Pass, check_order, cull

ROOT = Path(__file__).resolve().parent.parent
SIZE = dict(width=64, height=40)


def _scene(name):
    return clshade.load_scene(ROOT / "scenes" / name)


CASES = {
    "demo direct": ("demo.toml", {}, {}),
    "demo float": ("demo.toml", dict(supersample=2), dict(want_linear=True)),
    "demo gbuffer": ("demo.toml", {}, dict(want_gbuffer=True, want_shadow_maps=True)),
    "gouraud": ("demo.toml", dict(shading="gouraud"), {}),
    "flat": ("demo.toml", dict(shading="flat"), {}),
    "velocity blur": ("motion.toml", dict(motion_blur=4), {}),
    "camera blur": ("motion.toml", dict(motion_blur=4, motion_blur_method="camera"), {}),
    "reference": ("motion.toml", dict(motion_blur=3, motion_blur_method="reference"), {}),
    "velocities": ("motion.toml", dict(motion_blur=0), dict(want_gbuffer=True,
                                                          want_velocity=True)),
    "vertex shader": ("wave.toml", {}, {}),
    "pixel shader": ("toon.toml", {}, {}),
}

_OUTPUTS = {"want_linear": "linear", "want_gbuffer": "gbuffer",
            "want_shadow_maps": "shadow_maps", "want_velocity": "velocity"}


def _check(plan: list[Pass], frame) -> None:
    ran = [p.name for p in frame.stages]
    assert ran == [p.name for p in plan]
    assert [str(p).split(" ms ")[-1] for p in frame.stages] == \
        [str(p).split(" ms ")[-1] for p in plan]  # entries and details as printed
    # kernels launched pass by pass, in the plan's order (once a sub-frame for the reference)
    seq = []
    for name, *_ in frame.launches:
        if not seq or seq[-1] != name:
            seq.append(name)
    order = [n for n in ran if n in seq]
    assert seq == order * (len(seq) // len(order))
    for p in plan:
        mine = [(f, e, dict(d or {})) for n, f, e, d in frame.launches if n == p.name]
        entries = {e for _, e, _ in mine}
        assert entries <= set(p.entry) | set(p.variants), (p.name, entries)
        if p.kernel == "host":
            assert not mine
            continue
        assert entries & set(p.entry), f"{p.name} launched none of {p.entry}"
        own = p.kernel.split("+")[0]
        for f, e, d in mine:
            if f == own and e in p.entry:
                assert d == p.defines, (p.name, e, d, p.defines)


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_plan_printed_is_the_plan_run(renderer, case):
    scene, settings, wants = CASES[case]
    s = _scene(scene)
    outputs = ("image",) + tuple(_OUTPUTS[k] for k in wants)
    plan = renderer.plan(s, outputs=outputs, **SIZE, **settings)
    frame = renderer.render_frame(s, **dict(dict(want_linear=False), **wants), **SIZE,
                                  **settings)
    _check(plan, frame)
    assert renderer.stages is frame.stages


def test_the_gpu_profile_runs_its_plan_too(renderer):
    """Device scan and counted passes (sized from the frame before), the passes queued in
    early_head's groups (the plan lists them in that order): the same passes, their variants
    launched from the second frame on."""
    from clshade.frame.graph import head_groups

    g = clshade.Renderer()
    g.profile = dataclasses.replace(g.profile, device_scan=True, device_counts=True,
                                    bin_split=256, raster_split=8, tile_size=16,
                                    early_head=True)
    s = _scene("motion.toml")
    for i in range(2):
        plan = g.plan(s, **SIZE, motion_blur=4, time=0.1 * i)
        frame = g.render_frame(s, want_linear=False, **SIZE, motion_blur=4, time=0.1 * i)
        _check(plan, frame)
        # the view's rasteriser, the G-buffer, the shadow map and the shading, then the
        # velocities (which the shading does not read) while the device shades, the blur
        assert [p.name for p in plan][4:] == ["gbuffer", "shadow[0]", "shade", "velocity",
                                              "tiles", "blur"]
        assert [[p.name for p in grp] for grp in head_groups(plan)][1:] == [
            ["gbuffer"], ["shadow[0]", "shade"], ["velocity", "tiles", "blur"]]
    entries = [e for _, _, e, _ in frame.launches]
    assert {"setup_triangles_capped", "bin_write_capped"} <= set(entries)
    # (the counted passes' bin counts are zeroed by their setup: no clear_counts of their own)
    assert "clear_counts" not in entries
    assert "tiles of 16x16" in next(p for p in plan if p.name == "bin").detail


def test_explain_prints_the_passes_that_ran(capsys, tmp_path):
    from clshade.apps.cli import main

    out = tmp_path / "m.png"
    assert main(["render", str(ROOT / "scenes" / "motion.toml"), "--size", "64x40",
                 "--explain", "-o", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    names = [ln.split()[0] for ln in lines[1:] if ln and not ln.startswith(("total", "wrote"))]
    r = clshade.Renderer()
    assert names == [p.name for p in r.plan(_scene("motion.toml"), **SIZE)]


def test_passes_nobody_reads_are_culled(renderer):
    """No receiver: no shadow pass; nothing moving during the shutter, or a blur that reads
    no velocities: no velocity pass; the velocity pass where velocities are asked for."""
    demo = _scene("demo.toml")
    nobody = dataclasses.replace(demo, objects=[dataclasses.replace(o, receive_shadows=False)
                                                for o in demo.objects])
    assert any(p.name.startswith("shadow[") for p in renderer.plan(demo))
    assert not any(p.name.startswith("shadow[") for p in renderer.plan(nobody))
    motion = _scene("motion.toml")
    names = lambda **kw: [p.name for p in renderer.plan(motion, **kw)]  # noqa: E731
    assert "velocity" in names(motion_blur=4)
    assert "velocity" not in names(motion_blur=4, motion_blur_method="camera")
    assert "velocity" not in names(motion_blur=0)
    assert "velocity" in [p.name for p in renderer.plan(motion, outputs=("image", "velocity"),
                                                         motion_blur=0)]


def test_cull_and_order_checks():
    a = Pass("a", "k", ("x",), writes=("A",))
    b = Pass("b", "k", ("x",), reads=("A",), writes=("B",))
    c = Pass("c", "k", ("x",), reads=("A",), writes=("C",))
    assert [p.name for p in cull([a, b, c], {"B"})] == ["a", "b"]
    assert [p.name for p in cull([a, b, c], {"C"})] == ["a", "c"]
    assert cull([a, b, c], {"D"}) == []
    check_order([a, b, c], ())
    with pytest.raises(AssertionError, match="reads"):
        check_order([b, a], ())


def test_a_pass_touching_an_undeclared_buffer_fails(renderer, monkeypatch):
    """FrameContext.buf refuses a frame resource the current pass did not declare."""
    import clshade.pipeline as pipeline

    original = pipeline.vertex_pass

    def sloppy(scene, settings):  # vertex_obj left out of its reads
        return dataclasses.replace(original(scene, settings), reads=("positions", "normals"))

    monkeypatch.setattr(pipeline, "vertex_pass", sloppy)
    with pytest.raises(AssertionError, match="vertex_obj"):
        renderer.render(_scene("demo.toml"), **SIZE)


def test_head_groups_defer_only_what_the_shading_does_not_touch():
    """early_head's groups: a pass after the view's rasteriser moves behind the shading
    only where neither the shading nor a pass kept after it reads what it writes or writes
    what it reads or writes; the order of what stays is the plan's."""
    from clshade.frame.graph import Pass, head_groups

    def p(name, reads=(), writes=(), light=-1):
        return Pass(name, "k.cl", ("k",), reads=reads, writes=writes, light=light)

    plan = [p("raster", ("tris",), ("vis_id",)), p("gbuffer", ("vis_id",), ("gb",)),
            p("vel", ("vis_id",), ("gb_vel",)), p("scratch", ("vis_id",), ("tmp",)),
            p("prep", ("tmp",), ("shade_in",)), p("clobber", ("vis_id",), ("color",)),
            p("shadow", ("tris",), ("atlas",), light=0),
            p("shade", ("gb", "atlas", "shade_in"), ("color",)),
            p("blur", ("color", "gb_vel"), ("out",))]
    names = [[q.name for q in grp] for grp in head_groups(plan)]
    # scratch feeds what the shading reads, clobber writes what it writes: both stay
    assert names == [["raster"], ["gbuffer", "scratch", "prep", "clobber"],
                     ["shadow", "shade"], ["vel", "blur"]]
    flat = [q for grp in head_groups(plan) for q in grp]
    assert [[q.name for q in grp] for grp in head_groups(flat)] == names
    # no shadow pass: the rasteriser, then the rest as it is
    plain = [q for q in plan if q.light < 0 and q.name != "shade"]
    assert [[q.name for q in grp] for grp in head_groups(plain)] == [
        ["raster"], [q.name for q in plain[1:]]]
