"""Which of a scene's lights a frame needs: those that emit, and those whose shadows land."""

from __future__ import annotations


def _nonzero(c) -> bool:
    return any(x > 0.0 for x in c)


def active_lights(scene) -> list:
    """Lights that can contribute anything (a light with all-zero colours is skipped)."""
    return [lt for lt in scene.lights
            if _nonzero(lt.ambient) or _nonzero(lt.diffuse) or _nonzero(lt.specular)]


def shadow_lights(scene) -> list[int]:
    """Indices (into active_lights) of the lights that cast shadows onto something."""
    if not any(o.receive_shadows for o in scene.objects):
        return []
    return [i for i, lt in enumerate(active_lights(scene)) if lt.shadows]
