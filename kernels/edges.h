/* edges.h — exact edge functions of a TriSetup, shared by binning, fine raster and G-buffer.
 *
 * For the edge from vertex a to vertex b (dx = xb - xa, dy = yb - ya, 1/256 pixel units) and a
 * sample p, E(p) = dx*(py - ya) - dy*(px - xa), in 64-bit integers: exact, so two triangles
 * sharing an edge see the same values with opposite signs and never crack.  With the vertices
 * ordered for positive area, p is inside when all three E are >= 0, except that E == 0 counts
 * only on a top or left edge (the top-left rule of Direct3D and OpenGL): a pixel centre on a
 * shared edge belongs to exactly one of its triangles.  In y-down screen space with positive
 * area, a top edge has dy == 0 and dx > 0, a left edge has dy < 0.
 *
 * Edge k runs from vertex k to vertex k+1 (mod 3); the barycentric weight of vertex k is the
 * edge function of the opposite edge, E[(k+1)%3] / area.
 */
#ifndef CLSHADE_EDGES_H
#define CLSHADE_EDGES_H
#include "clshade.h"

typedef struct {
    long dx[3], dy[3];  /* edge deltas */
    long e[3];          /* E at the centre of pixel (ox, oy) */
    long min[3];        /* coverage needs E >= min: 0 on a top-left edge, 1 otherwise */
} Edges;

inline Edges edges_at(const TriSetup t, const int ox, const int oy)
{
    const long x[3] = { t.xy01.x, t.xy01.z, t.xy2f.x };
    const long y[3] = { t.xy01.y, t.xy01.w, t.xy2f.y };
    const long px = (long)ox * SUBPIXEL_ONE + SUBPIXEL_HALF;
    const long py = (long)oy * SUBPIXEL_ONE + SUBPIXEL_HALF;
    Edges g;
    /* excerpt: edge-functions */
    for (int k = 0; k < 3; ++k) {
        const int j = (k + 1) % 3;
        g.dx[k] = x[j] - x[k];
        g.dy[k] = y[j] - y[k];
        g.e[k] = g.dx[k] * (py - y[k]) - g.dy[k] * (px - x[k]);
        const bool top_left = g.dy[k] < 0 || (g.dy[k] == 0 && g.dx[k] > 0);
        g.min[k] = top_left ? 0 : 1;
    }
    /* end excerpt */
    return g;
}

/* Whether every edge function of g over the samples up to `reach` subpixels from its origin
 * in x and y fits in 32 bits (|E| + (|dx| + |dy|) reach < 2^31): then they can be evaluated
 * in 32-bit integers, the same values as in 64 bits, and converted to the same floats. */
inline bool edges_fit_32(const Edges g, const ulong reach)
{
    bool fit = true;
    for (int k = 0; k < 3; ++k)
        fit = fit && l_abs(g.e[k]) + (l_abs(g.dx[k]) + l_abs(g.dy[k])) * reach < 0x7fffffffUL;
    return fit;
}

/* Where sample (x, y) lies on the visible triangle t: its z_ndc, interpolated linearly in
 * screen space (as depth is), and its perspective-correct barycentric coordinates in the
 * *source* triangle (clipping made new vertices; TriSetup.bary* say where they lie in it),
 * with which any per-vertex attribute interpolates as a GLSL varying would. */
typedef struct {
    float3 b;
    float depth;
} SurfacePoint;

/* perspective-correct barycentrics in the source triangle from screen-space weights
 * (l0, l1, l2) of the record's vertices */
inline float3 source_bary(const TriSetup t, const float l0, const float l1, const float l2)
{
    float p0 = l0 * t.invw.x, p1 = l1 * t.invw.y, p2 = l2 * t.invw.z;
    const float ps = p0 + p1 + p2;
    p0 /= ps; p1 /= ps; p2 /= ps;
    return p0 * t.bary0.xyz + p1 * t.bary1.xyz + p2 * t.bary2.xyz;
}

inline SurfacePoint surface_point(const TriSetup t, const int x, const int y)
{
    const Edges g = edges_at(t, x, y);
    /* screen-space barycentrics: weight of vertex k is the opposite edge */
    const float inv_area = t.depth.w;
    const float l0 = (float)g.e[1] * inv_area, l1 = (float)g.e[2] * inv_area,
                l2 = (float)g.e[0] * inv_area;
    SurfacePoint s;
    s.depth = l0 * t.depth.x + l1 * t.depth.y + l2 * t.depth.z;
    s.b = source_bary(t, l0, l1, l2);  /* perspective correction */
    return s;
}

#endif
