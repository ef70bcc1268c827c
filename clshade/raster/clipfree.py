"""Which objects of a raster pass need no clipping, proved on the host from their bounds.

setup.cl clips a triangle only where a vertex lies beyond the near plane or outside the
guard band; a pass that reserves a record slot a triangle (setup.cl's count_slots and
setup_slots) counts every triangle only to find those.  An object whose whole bounding box
maps inside those planes has none: its triangles take one slot each, at places the host
knows, and only the other objects' triangles are counted (``ReadBack`` in rasterizer.py).

The test is conservative.  The device transforms in float32 (the modelview rounded to
float32, then the projection); each plane distance it computes is within a few float32
units of the sum of the absolute terms of the product, so a box passes only where its
nearest corner is inside every plane by MARGIN of the largest such sum over its corners
(a plane distance is linear over the box and the sum of absolute terms convex: their
extremes are at corners).
"""

from __future__ import annotations

import numpy as np

from .rasterizer import setup_entries

#: setup.cl's GUARD_BAND (its default, in units of w)
GUARD_BAND = 4.0
#: the share of the largest absolute-term sum by which a box must be inside every plane:
#: some 400 times the rounding of the device's two float32 matrix products
MARGIN = 1e-4
#: the planes setup.cl clips against, as coefficients of (x, y, z, w): inside where >= 0
PLANES = np.array([[0.0, 0.0, -1.0, 1.0],
                   [-1.0, 0.0, 0.0, GUARD_BAND], [1.0, 0.0, 0.0, GUARD_BAND],
                   [0.0, -1.0, 0.0, GUARD_BAND], [0.0, 1.0, 0.0, GUARD_BAND]])
_SIDES = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)])


def clip_free(proj: np.ndarray, modelviews: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Per object, whether every point of its box ``bounds`` (N, 2, 3: min, max in its own
    frame) is, through its modelview (N, 4, 4) and the projection (4, 4), inside the near
    plane and the guard band with room for the device's rounding.  (N,) bool."""
    n = len(bounds)
    if not n:
        return np.zeros(0, bool)
    corners = np.ones((n, 8, 4))
    corners[:, :, :3] = bounds[:, _SIDES, (0, 1, 2)]
    eye = np.einsum("nij,nkj->nki", modelviews, corners)
    dist = np.einsum("ki,ij,nmj->nmk", PLANES, proj, eye)  # (n, 8 corners, 5 planes)
    # the sums of absolute terms: |planes| |proj| (|modelview| |corner|)
    terms = np.einsum("ki,ij,nmj->nmk", np.abs(PLANES), np.abs(proj),
                      np.einsum("nij,nkj->nki", np.abs(modelviews), np.abs(corners)))
    room = MARGIN * terms.max(axis=(1, 2))
    with np.errstate(invalid="ignore"):
        ok = dist.min(axis=1).min(axis=1) > room
    return ok & np.isfinite(dist).all(axis=(1, 2)) & np.isfinite(room)


def clipped_runs(free: np.ndarray, first: np.ndarray, count: np.ndarray) -> list:
    """The triangle ranges [a, b) that may need clipping: those of the objects that are not
    ``free``, objects ``first[i] .. first[i] + count[i]`` in the pass's triangle list
    (ascending), with neighbouring ranges merged."""
    runs: list = []
    for i in np.flatnonzero(~free & (count > 0)):
        a, b = int(first[i]), int(first[i] + count[i])
        if runs and runs[-1][1] == a:
            runs[-1] = (runs[-1][0], b)
        else:
            runs.append((a, b))
    return runs


def clip_test_off(profile, ntris: int, settings) -> str | None:
    """Why a pass of ``ntris`` triangles with a record slot a triangle counts every one of
    them rather than run the host's clip test; None where it runs it."""
    if settings.vertex_shader:
        return "a vertex shader moves them"
    if ntris < max(profile.clip_test_min, 1):
        return (f"fewer than the {max(profile.clip_test_min, 1)} at which the host's clip "
                "test pays")
    return None


def pass_clip_runs(fc, view: np.ndarray, proj: np.ndarray, ntris: int,
                   casters: bool = False):
    """The clipped_runs of a raster pass of frame ``fc`` through ``view`` and ``proj`` over
    its ``ntris`` triangles ('tris', or with ``casters`` 'caster_tris'); None where the pass
    counts every triangle anyway (no record slot a triangle, or fewer triangles than
    DeviceProfile.clip_test_min) or the host cannot tell (a vertex shader moves them)."""
    objects = fc.scene.objects
    if (not objects or setup_entries(fc.profile, ntris)[0] != "count_slots"
            or clip_test_off(fc.profile, ntris, fc.settings) is not None):
        return None
    models = fc.model_matrices()
    first, count = fc.layout.caster_runs if casters else fc.layout.tri_runs
    return clipped_runs(clip_free(proj, view @ models, fc.layout.bounds), first, count)
