"""Independent numpy references: the rasteriser's fixed-point rules, and ray-cast lighting.

Nothing here imports clshade's kernels or renderer; the lighting reference intersects rays
with the analytic surfaces, not the tessellated meshes.
"""

from __future__ import annotations

import numpy as np

SUB = 256  # 1/256 pixel


def snap(clip: np.ndarray, width: int, height: int) -> np.ndarray:
    """Screen positions in 1/256 pixel, as setup.cl snaps them (float32, no FMA, rint)."""
    c = clip.astype(np.float32)
    rw = np.float32(1.0) / c[:, 3]
    nx, ny = c[:, 0] * rw, c[:, 1] * rw
    sx = (nx * np.float32(0.5) + np.float32(0.5)) * np.float32(width * SUB)
    sy = (np.float32(0.5) - ny * np.float32(0.5)) * np.float32(height * SUB)
    return np.stack([np.rint(sx), np.rint(sy)], 1).astype(np.int64)


def coverage(s: np.ndarray, width: int, height: int) -> np.ndarray:
    """(height, width) bool: pixel centres inside triangle s (3x2 int, 1/256 px), top-left rule."""
    area = (s[1, 0] - s[0, 0]) * (s[2, 1] - s[0, 1]) - (s[1, 1] - s[0, 1]) * (s[2, 0] - s[0, 0])
    if area == 0:
        return np.zeros((height, width), bool)
    if area < 0:
        s = s[[0, 2, 1]]
    py, px = np.mgrid[0:height, 0:width].astype(np.int64)
    px, py = px * SUB + SUB // 2, py * SUB + SUB // 2
    inside = np.ones((height, width), bool)
    for k in range(3):
        a, b = s[k], s[(k + 1) % 3]
        dx, dy = b[0] - a[0], b[1] - a[1]
        e = dx * (py - a[1]) - dy * (px - a[0])
        top_left = dy < 0 or (dy == 0 and dx > 0)
        inside &= (e >= 0) if top_left else (e > 0)
    return inside


def grow(mask: np.ndarray, n: int) -> np.ndarray:
    """``mask`` dilated by ``n`` pixels (4-neighbourhood, n times)."""
    for _ in range(n):
        g = mask.copy()
        g[1:] |= mask[:-1]
        g[:-1] |= mask[1:]
        g[:, 1:] |= mask[:, :-1]
        g[:, :-1] |= mask[:, 1:]
        mask = g
    return mask


def coverage_counts(clip, tris, width, height):
    """Per pixel, how many of the triangles cover it; and the lowest-index owner."""
    s = snap(np.asarray(clip), width, height)
    count = np.zeros((height, width), np.int64)
    owner = np.full((height, width), -1, np.int64)
    for i, t in enumerate(tris):
        c = coverage(s[list(t)], width, height)
        count += c
        owner[c & (owner < 0)] = i
    return count, owner


# ---------------------------------------------------------------------------- lighting

def look_at(eye, target, up):
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    return s, u, -f  # camera axes in world space


def camera_rays(eye, target, up, fov, width, height):
    """World-space unit directions through every pixel centre, (H, W, 3)."""
    s, u, back = look_at(eye, target, up)
    t = np.tan(np.radians(fov) / 2)
    aspect = width / height
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * t * aspect
    y = (1 - (np.arange(height) + 0.5) / height * 2) * t
    d = x[None, :, None] * s + y[:, None, None] * u - back
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def hit_sphere(eye, dirs, centre, radius):
    """Distance along each ray to the sphere (inf if missed) and the ray's closest-approach
    distance from the centre (for a silhouette margin)."""
    oc = np.asarray(eye, float) - centre
    b = (dirs * oc).sum(-1)
    c = (oc * oc).sum() - radius * radius
    disc = b * b - c
    t = np.where(disc >= 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    t = np.where(t > 0, t, np.inf)
    closest = np.sqrt(np.maximum((oc * oc).sum() - b * b, 0))
    return t, closest


def hit_plane_y(eye, dirs, y0):
    t = (y0 - eye[1]) / np.where(np.abs(dirs[..., 1]) > 1e-12, dirs[..., 1], 1e-12)
    return np.where(t > 0, t, np.inf)


def phong(P, N, eye, mat, lights, ambient, model="phong"):
    """The Phong lighting equation at world points P with unit normals N, (..., 3)."""
    V = np.asarray(eye, float) - P
    V /= np.maximum(np.linalg.norm(V, axis=-1, keepdims=True), 1e-30)
    c = np.asarray(mat["emission"], float) + np.asarray(mat["ambient"]) * np.asarray(ambient)
    c = np.broadcast_to(c, P.shape).copy()
    for lt in lights:
        if lt["type"] == "directional":
            d = np.asarray(lt["direction"], float)
            L = np.broadcast_to(-d / np.linalg.norm(d), P.shape)
            f = np.ones(P.shape[:-1])
        else:
            to = np.asarray(lt["position"], float) - P
            dist = np.linalg.norm(to, axis=-1)
            L = to / dist[..., None]
            k = lt.get("attenuation", (1, 0, 0))
            f = 1.0 / (k[0] + k[1] * dist + k[2] * dist**2)
            if lt["type"] == "spot":
                axis = np.asarray(lt["direction"], float)
                axis /= np.linalg.norm(axis)
                cos_a = (-L * axis).sum(-1)
                ci, co = np.cos(np.radians(lt["inner_cone"])), np.cos(np.radians(lt["outer_cone"]))
                f = f * (np.clip((cos_a - co) / (ci - co), 0, 1) if ci > co
                         else (cos_a >= co).astype(float))  # inner = outer: a hard edge
        ndl = (N * L).sum(-1)
        if model == "blinn":
            H = L + V
            H /= np.linalg.norm(H, axis=-1, keepdims=True)
            rv = (N * H).sum(-1)
        else:
            R = 2 * ndl[..., None] * N - L
            rv = (R * V).sum(-1)
        spec = np.where(ndl > 0, np.maximum(rv, 0) ** mat["shininess"], 0.0)
        term = (np.asarray(mat["ambient"]) * lt.get("ambient", (0, 0, 0))
                + np.maximum(ndl, 0)[..., None] * np.asarray(mat["diffuse"]) * lt["diffuse"]
                + spec[..., None] * np.asarray(mat["specular"]) * lt["specular"])
        c += f[..., None] * term
    return np.clip(c, 0, 1)


# ---------------------------------------------------------------------------- textures

def srgb_decode(c):
    """The sRGB transfer function undone (IEC 61966-2-1)."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def wrap_index(i, n, mode):
    if mode == "clamp":
        return np.clip(i, 0, n - 1)
    if mode == "mirror":
        m = np.mod(i, 2 * n)
        return np.where(m < n, m, 2 * n - 1 - m)
    return np.mod(i, n)


def texel_nearest(tex, u, v, mode="repeat"):
    """The texel of (h, w, C) ``tex`` under (u, v): (0, 0) the image's bottom-left corner."""
    h, w = tex.shape[:2]
    i = wrap_index(np.floor(u * w).astype(int), w, mode)
    j = wrap_index(np.floor((1 - v) * h).astype(int), h, mode)
    return tex[j, i]


def texel_bilinear(tex, u, v, mode="repeat"):
    h, w = tex.shape[:2]
    s, t = u * w - 0.5, (1 - v) * h - 0.5
    x0, y0 = np.floor(s).astype(int), np.floor(t).astype(int)
    fx, fy = (s - x0)[..., None], (t - y0)[..., None]

    def at(x, y):
        return tex[wrap_index(y, h, mode), wrap_index(x, w, mode)]

    return ((at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy)
            + (at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx) * fy)


def textured_ground_truth(pixels, eye, target, up, fov, width, height, size, uv_scale,
                          sub=12):
    """A textured plane y = 0 of side ``size`` (clshade.plane's UVs times ``uv_scale``): each
    pixel's mean over sub x sub rays of the level-0 texel (sRGB ``pixels`` decoded) each ray
    hits, i.e. the texture integrated over the pixel, which filtering approximates; and
    which pixels lie wholly on the plane."""
    s_, u_, back = look_at(eye, target, up)
    t = np.tan(np.radians(fov) / 2)
    ys, xs = np.mgrid[0:height * sub, 0:width * sub]
    xn = ((xs + 0.5) / (width * sub)) * 2 - 1
    yn = 1 - ((ys + 0.5) / (height * sub)) * 2
    d = (xn[..., None] * t * (width / height) * s_ + yn[..., None] * t * u_ - back)
    hit = d[..., 1] < 0
    k = np.where(hit, -eye[1] / np.where(hit, d[..., 1], -1.0), 0.0)
    x, z = eye[0] + k * d[..., 0], eye[2] + k * d[..., 2]
    inside = hit & (np.abs(x) < size / 2) & (np.abs(z) < size / 2)
    u = (x / size + 0.5) * uv_scale[0]
    v = (0.5 - z / size) * uv_scale[1]
    c = texel_nearest(srgb_decode(np.asarray(pixels) / 255.0), u, v) * inside[..., None]
    return (c.reshape(height, sub, width, sub, -1).mean((1, 3)),
            inside.reshape(height, sub, width, sub).all((1, 3)))
