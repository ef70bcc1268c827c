"""Which of a scene's lights a frame needs: those that emit, and those whose shadows land."""

from __future__ import annotations


def nonzero(c) -> bool:
    """Whether any component of a colour is above zero."""
    return any(x > 0.0 for x in c)


def emits(light) -> bool:
    """Whether a light can contribute anything (all-zero colours: it is skipped).  Lights are
    frozen, so the answer is kept on the light."""
    e = light.__dict__.get("_emits")
    if e is None:
        e = nonzero(light.ambient) or nonzero(light.diffuse) or nonzero(light.specular)
        object.__setattr__(light, "_emits", e)
    return e


def active_lights(scene) -> list:
    """Lights that can contribute anything, in the scene's order."""
    return [lt for lt in scene.lights if emits(lt)]


def shadow_lights(scene) -> list[int]:
    """Indices (into active_lights) of the lights that cast shadows onto something."""
    if not any(o.receive_shadows for o in scene.objects):
        return []
    return [i for i, lt in enumerate(active_lights(scene)) if lt.shadows]
