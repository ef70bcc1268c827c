/* shade.cl — lighting kernels: per pixel (Phong, Blinn-Phong, single terms), per vertex
 * (Gouraud) and per face (flat).  All evaluate shade_point() of lighting.h.
 *
 * Kernels
 *   shade_pixels(gb_normal, gb_pos, gb_obj, materials, lights, ambient, faces, atlas, width,
 *                out)
 *       one work-item per sample; out[i] = lit colour, untouched where gb_obj is NO_OBJECT.
 *   light_vertices(eye_pos, eye_nrm, vertex_obj, materials, lights, ambient, faces, atlas,
 *                  count, out)
 *       one work-item per vertex; out = colour per vertex, for Gouraud interpolation.
 *   shade_pixels_mapped(gb_normal, gb_pos, gb_obj, materials, lights, ambient, faces, atlas,
 *                       width, maps, out)
 *       shade_pixels for textured frames with specular or emission maps: maps[2i] multiplies
 *       the material's specular colour and maps[2i + 1] its emission (texture.cl).
 *   shade_visible(vis_id, tris, src_tris, eye_pos, eye_nrm, materials, lights, ambient,
 *                 faces, atlas, background, srgb, width, out_u8)
 *       one work-item per pixel, for frames with one sample a pixel that keep no G-buffer:
 *       the visible surface (surface.h, as build_gbuffer stores it) lit as shade_pixels
 *       lights it and encoded as resolve encodes it, straight into the 8-bit output; the
 *       same bytes as build_gbuffer + shade_pixels + resolve, without the G-buffer's 150
 *       bytes a pixel of memory traffic.
 *   light_faces(tris, eye_pos, materials, lights, ambient, faces, atlas, count, out)
 *       one work-item per source triangle; the equation at the face's centroid with its
 *       geometric normal, so each face has one colour (flat shading).
 * Buffers
 *   gb_normal, gb_pos, gb_obj   the G-buffer (gbuffer.cl)
 *   materials   Material[objects]   lights   Light[NUM_LIGHTS], eye space (clshade.h)
 *   ambient     float4              global ambient light A (rgb)
 *   out         float4[]            colour, rgb in [0, 1], a = 1
 *   vis_id, tris, src_tris, eye_nrm   the visibility buffer and geometry (gbuffer.cl)
 *   background  float4              rgb where no surface was drawn; srgb  int  1: sRGB output
 *   out_u8      uchar[3 W H]        packed rgb (resolve.cl)
 *   faces, atlas                ShadowFace[] and the shadow-map atlas (float z_ndc), read only
 *                               for lights in SHADOW_MASK
 *   width       int                 samples per row;  count  int  vertices or triangles
 * Defines: NUM_LIGHTS, LIGHT_KINDS, TERMS, SPECULAR_MODEL, SHADOW_* (lighting.h, shadow.h);
 * PREFETCH_AHEAD (shade_visible; surface.h, 0 by default: CPUs' caches asked ahead);
 * SCALAR_SHADING 1 (shade_pixels and shade_visible; frames without a user shader,
 * shadowed only by the hard or PCF filters): the equation in scalar components
 * (lighting_scalar.h), SHADE_LANES (8) samples of a row a work-item, work-item g taking
 * samples x0 .. x0 + SHADE_LANES - 1 of row y, (y, x0 / SHADE_LANES) = divmod(g,
 * ceil(width / SHADE_LANES)) (launched over ceil(width / SHADE_LANES) work-items a row,
 * a band of rows from an offset of whole rows): a CPU's compiler vectorises them; the same
 * bytes as a sample a work-item;
 * VERTEX_TINT 1 (shade_pixels, shade_pixels_mapped, light_vertices, light_faces): out holds,
 * on entry, each point's colour (its vertex colour, interpolated by build_gbuffer, or per
 * vertex or face from the mesh; times its base-colour texel, texture.cl), which multiplies
 * the material's ambient and diffuse colours before lighting.
 */
#include "lighting.h"
#include "surface.h"
#include "encode.h"

#ifndef VERTEX_TINT
#define VERTEX_TINT 0
#endif

/* the material at a point, its ambient and diffuse colours times the point's vertex colour
 * c (out[i] on entry) where VERTEX_TINT is on.  A macro, so that without it out is not read
 * (and no pointer is passed to an inline function: Oclgrind cannot run the noalias scopes
 * LLVM then adds). */
inline Material tint_material(Material m, const float4 c)
{
    m.ambient = (float4)(m.ambient.xyz * c.xyz, m.ambient.w);
    m.diffuse = (float4)(m.diffuse.xyz * c.xyz, m.diffuse.w);
    return m;
}
#if VERTEX_TINT
#define TINTED(m, colours, i) tint_material(m, colours[i])
#else
#define TINTED(m, colours, i) (m)
#endif

#if SHADOW_MASK
#define ROTATION(x, y) pixel_rotation(x, y)
#else
#define ROTATION(x, y) 0.0f
#endif

/* shade_pixels's sample i, in vectors (lighting.h): out[i] lit where gb_obj holds an object
 * (a macro, as TINTED: no pointer passed to an inline function) */
#define SHADE_SAMPLE(i)                                                                     \
    do {                                                                                    \
        const int s_ = (i), obj_ = gb_obj[s_];                                              \
        if (obj_ != NO_OBJECT)                                                              \
            out[s_] = (float4)(shade_point(gb_pos[s_].xyz, gb_normal[s_].xyz,               \
                                           TINTED(materials[obj_], out, s_), lights,        \
                                           ambient.xyz, faces, atlas,                       \
                                           ROTATION(s_ % width, s_ / width)), 1.0f);        \
    } while (0)

#if SCALAR_SHADING
#include "lighting_scalar.h"
#ifndef SHADE_LANES
#define SHADE_LANES 8
#endif
/* a sample's position and normal: each float4's w read too and subtracted (+0: gb_pos.w - 1
 * and gb_normal.w where there is an object), which leaves every value as it is (x - +0 is
 * x, -0 included): a group of loads with a gap in it would keep the compiler's vector loop
 * from running on 8 of 8 samples */
#define SAMPLE_P(i) s3(gp[4 * (i)] - (gp[4 * (i) + 3] - 1.0f),                               \
                       gp[4 * (i) + 1] - (gp[4 * (i) + 3] - 1.0f),                           \
                       gp[4 * (i) + 2] - (gp[4 * (i) + 3] - 1.0f))
#define SAMPLE_N(i) s3(gn[4 * (i)] - gn[4 * (i) + 3], gn[4 * (i) + 1] - gn[4 * (i) + 3],       \
                       gn[4 * (i) + 2] - gn[4 * (i) + 3])
/* a sample's tinting colour (VERTEX_TINT: out[i] on entry), its w read too and taken
 * away (w - w is +0 for the finite alpha every colour holds), as SAMPLE_P's */
#define SAMPLE_TINT(i) s3(of[4 * (i)] - (of[4 * (i) + 3] - of[4 * (i) + 3]),                  \
                          of[4 * (i) + 1] - (of[4 * (i) + 3] - of[4 * (i) + 3]),              \
                          of[4 * (i) + 2] - (of[4 * (i) + 3] - of[4 * (i) + 3]))

/* Lane j's position and normal in a run's pn[6 * SHADE_LANES] (x, y, z of P, then of N,
 * SHADE_LANES floats each) */
#define LANE_P(pn, j) s3((pn)[j], (pn)[SHADE_LANES + (j)], (pn)[2 * SHADE_LANES + (j)])
#define LANE_N(pn, j) s3((pn)[3 * SHADE_LANES + (j)], (pn)[4 * SHADE_LANES + (j)],            \
                         (pn)[5 * SHADE_LANES + (j)])
/* lane j's tinting colour in tn[3 * SHADE_LANES] (VERTEX_TINT; else none, 1) */
#if VERTEX_TINT
#define LANE_TINT(tn, j) s3((tn)[j], (tn)[SHADE_LANES + (j)], (tn)[2 * SHADE_LANES + (j)])
#else
#define LANE_TINT(tn, j) s3(1.0f, 1.0f, 1.0f)
#endif


/* The lanes of a run of n samples of one object (its material's floats at m), positions
 * and normals in pn (with VERTEX_TINT, their tinting colours in tn): each one's colour,
 * clamped, in col (r, g, b, SHADE_LANES floats each); false (nothing written) where a
 * light's cube of maps gives the run's samples different faces, for the caller to shade
 * them a sample at a time.  Without shadows, one vectorised loop.
 * With them, three steps: each shadowed light's receivers for the whole run, in a
 * vectorised loop; then each receiver's taps (its own texels), lane by lane; then the
 * equation for the run with those visibilities, in another vectorised loop.  (Keeping the
 * equation's terms from the first loop for the last, rather than computing them there, was
 * slower: the first loop then held more than the registers do.) */
CLSHADE_ALWAYS_INLINE bool shade_run(const float *pn, const float *tn, const int n,
                                     __global const float *m,
                                     __global const Light *lights, const float4 ambient,
                                     __global const ShadowFace *faces,
                                     __global const float *atlas, float *col)
{
    __global const float *lf = (__global const float *)lights;
#if SHADOW_MASK
    const bool receives = m[MF_PARAMS + 1] > 0.5f;
    /* each shadowed light's visibility, and its att * spot and direction (the first loop's,
     * kept for the last) */
    float vis[NUM_LIGHTS * SHADE_LANES], fl[NUM_LIGHTS * 4 * SHADE_LANES];
#define FL(k, f, j) fl[((k) * 4 + (f)) * SHADE_LANES + (j)]
#pragma unroll
    for (int k = 0; k < NUM_LIGHTS; ++k) {
        if (!(((ulong)(SHADOW_MASK) >> k) & 1UL))
            continue;
        __global const float *l = lf + LIGHT_FLOATS * k;
        int fi = lights[k].kind.y;
        const int nf = lights[k].kind.z;
        if (nf == 6) {
            /* a cube: each lane's face, shadow_visibility's choice (the one whose axis is
             * nearest the direction to P: the largest w, the first of equals), and the
             * run's face where every lane chose it */
            int face[SHADE_LANES];
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
            for (int j = 0; j < n; ++j) {
                const S3 P = LANE_P(pn, j);
                float best = -INFINITY;
                int chosen = fi;
#pragma unroll
                for (int q = 0; q < 6; ++q) {
                    __global const float *r3 = (__global const float *)(faces + fi + q) + 12;
                    const float w = S_ROW(r3, P.x, P.y, P.z, 1.0f);
                    chosen = w > best ? fi + q : chosen;
                    best = w > best ? w : best;
                }
                face[j] = chosen;
            }
            bool one = true;
            for (int j = 1; j < n; ++j)
                one = one && face[j] == face[0];
            if (!one)
                return false;
            fi = face[0];
        } else if (nf != 1) {
            return false;
        }
        __global const float *fc = (__global const float *)(faces + fi);
        __global const int *fm = (__global const int *)(faces + fi);
        float rx[SHADE_LANES], ry[SHADE_LANES], rz[SHADE_LANES], gx[SHADE_LANES],
            gy[SHADE_LANES];
        int need[SHADE_LANES];
#if GRID_ROWS
        /* a lane's footprint: its first texel in the atlas (-1: no lookup; -2: over the
         * map's edge, grid_taps then), and the depth each tap of a row compares with
         * before the row's own term (the receiver's plane across: rz + gx * x) */
        int tap_at[SHADE_LANES];
        float across[SHADE_LANES * SHADOW_TAPS];
        const int mx = fm[FF_MAP], mw = fm[FF_MAP + 1], mh = fm[FF_MAP + 2];
#endif
        /* the loop twice, for an orthographic map and a perspective one (o a constant in
         * each: the other's conversions left out) */
        const int ortho = fm[FF_MAP + 3] ? 1 : 0;
#pragma unroll
        for (int o = 0; o < 2; ++o) {
            if (o != ortho)
                continue;
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
            for (int j = 0; j < n; ++j) {
                const S3 P = LANE_P(pn, j), N = LANE_N(pn, j);
                S3 L;
                const float factor = s_light(LIGHT_KIND(k), l, P, N, &L);
                FL(k, 0, j) = factor;
                FL(k, 1, j) = L.x;
                FL(k, 2, j) = L.y;
                FL(k, 3, j) = L.z;
                /* where shade_point looks the light up */
                need[j] = receives && s3_dot(N, L) > 0.0f && (SHADOW_ONLY || factor > 0.0f);
                s_receiver(l, fc, fm, o, P, N, L, rx + j, ry + j, rz + j, gx + j, gy + j);
#if GRID_ROWS
                const int x0 = (int)f_floor(rx[j] + GRID_O0);
                const int y0 = (int)f_floor(ry[j] + GRID_O0);
                const bool inside = x0 >= 0 && y0 >= 0 && x0 + SHADOW_TAPS <= mw
                                    && y0 + SHADOW_TAPS <= mh;
                tap_at[j] = !need[j] ? -1 : inside ? mx + y0 * mw + x0 : -2;
#pragma unroll
                for (int a = 0; a < SHADOW_TAPS; ++a)
                    across[j * SHADOW_TAPS + a] = rz[j] + gx[j] * GRID_X(a);
#endif
            }
        }
        const int4 map = faces[fi].map;
#pragma clang loop vectorize(disable)
        for (int j = 0; j < n; ++j) {
            const Receiver rc = {rx[j], ry[j], rz[j], (float2)(gx[j], gy[j])};
#if GRID_ROWS
            const int at = tap_at[j];
            float v = 1.0f;
            if (at >= 0) /* grid_taps's rows, their depths half found already */
                v = grid_rows(atlas + at, mw, across + j * SHADOW_TAPS, gy[j]);
            else if (at == -2)
                v = grid_taps(atlas, map, rc);
            vis[k * SHADE_LANES + j] = v;
#else
            vis[k * SHADE_LANES + j] = need[j] ? grid_taps(atlas, map, rc) : 1.0f;
#endif
        }
    }
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
    for (int j = 0; j < n; ++j) {
        const S3 P = LANE_P(pn, j), N = LANE_N(pn, j), V = s_view(P);
        const S3 tint = LANE_TINT(tn, j);
        S3 c = s_start(m, ambient, tint);
#pragma unroll
        for (int k = 0; k < NUM_LIGHTS; ++k) {
            __global const float *l = lf + LIGHT_FLOATS * k;
            S3 L;
            if ((((ulong)(SHADOW_MASK) >> k) & 1UL))
                s_add_light(&c, s_terms(FL(k, 0, j), s3(FL(k, 1, j), FL(k, 2, j), FL(k, 3, j)),
                                        l, N, V, m, tint), vis[k * SHADE_LANES + j]);
            else
                s_add_light(&c, s_light_terms(LIGHT_KIND(k), l, P, N, V, m, tint, &L), 1.0f);
        }
        c = s_finish(c);
#undef FL
        col[j] = c.x;
        col[SHADE_LANES + j] = c.y;
        col[2 * SHADE_LANES + j] = c.z;
    }
    return true;
#else
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
    for (int j = 0; j < n; ++j) {
        const S3 c = s_shade_point(LANE_P(pn, j), LANE_N(pn, j), m, lf, ambient,
                                   LANE_TINT(tn, j));
        col[j] = c.x;
        col[SHADE_LANES + j] = c.y;
        col[2 * SHADE_LANES + j] = c.z;
    }
    return true;
#endif
}

/* work-item g's run of lanes (SCALAR_SHADING): samples x0 .. x0 + n - 1 of row y, the
 * first of them first = y * width + x0, (y, x0 / SHADE_LANES) = divmod(g, chunks) with
 * chunks = ceil(width / SHADE_LANES) */
#define LANE_RUN(width)                                                                     \
    const int g_ = get_global_id(0);                                                        \
    const int chunks = ((width) + SHADE_LANES - 1) / SHADE_LANES;                           \
    const int y = g_ / chunks, x0 = (g_ - y * chunks) * SHADE_LANES;                        \
    const int first = y * (width) + x0, n = i_min(SHADE_LANES, (width) - x0)
#endif

/* shade_pixels: a sample a work-item (SHADE_SAMPLE, lighting.h).  With SCALAR_SHADING, in
 * scalar components (lighting_scalar.h), work-item g a run of SHADE_LANES samples of a row
 * (LANE_RUN): a run of one object's samples (as most are) is lit by shade_run, its material
 * read once for all lanes; a run over an object's edge, or over two faces of a light's cube
 * of shadow maps, a sample at a time; a run of background not at all.  The same bytes
 * either way. */
__kernel void shade_pixels(__global const float4 *gb_normal, __global const float4 *gb_pos,
                           __global const int *gb_obj, __global const Material *materials,
                           __global const Light *lights, const float4 ambient,
                           __global const ShadowFace *faces, __global const float *atlas,
                           const int width, __global float4 *out)
{
#if SCALAR_SHADING
    LANE_RUN(width);
    const int end = first + n;
    int same = gb_obj[first];
    for (int i = first + 1; i < end; ++i)
        same = gb_obj[i] == same ? same : NO_OBJECT - 1;
    if (same == NO_OBJECT)
        return; /* background only */
    if (same == NO_OBJECT - 1) { /* an edge */
        for (int i = first; i < end; ++i)
            SHADE_SAMPLE(i);
        return;
    }
    __global const float *gp = (__global const float *)gb_pos;
    __global const float *gn = (__global const float *)gb_normal;
    __global float *of = (__global float *)out;
    float pn[6 * SHADE_LANES], tn[3 * SHADE_LANES], col[3 * SHADE_LANES];
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
    for (int j = 0; j < n; ++j) {
        const S3 P = SAMPLE_P(first + j), N = SAMPLE_N(first + j);
        pn[j] = P.x;
        pn[SHADE_LANES + j] = P.y;
        pn[2 * SHADE_LANES + j] = P.z;
        pn[3 * SHADE_LANES + j] = N.x;
        pn[4 * SHADE_LANES + j] = N.y;
        pn[5 * SHADE_LANES + j] = N.z;
#if VERTEX_TINT
        const S3 c = SAMPLE_TINT(first + j);
        tn[j] = c.x;
        tn[SHADE_LANES + j] = c.y;
        tn[2 * SHADE_LANES + j] = c.z;
#endif
    }
    if (!shade_run(pn, tn, n, (__global const float *)(materials + same), lights, ambient,
                   faces, atlas, col)) { /* a cube's faces differ across the run */
        for (int i = first; i < end; ++i)
            SHADE_SAMPLE(i);
        return;
    }
    of += 4 * first;
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
    for (int j = 0; j < n; ++j) {
        of[4 * j] = col[j];
        of[4 * j + 1] = col[SHADE_LANES + j];
        of[4 * j + 2] = col[2 * SHADE_LANES + j];
        of[4 * j + 3] = 1.0f;
    }
#else
    SHADE_SAMPLE(get_global_id(0));
#endif
}

/* the material with its specular and emission colours times the specular and emission
 * maps' texels at the point (texture.cl's maps_out) */
inline Material mapped_material(Material m, const float4 spec, const float4 emit)
{
    m.specular = (float4)(m.specular.xyz * spec.xyz, m.specular.w);
    m.emission = (float4)(m.emission.xyz * emit.xyz, m.emission.w);
    return m;
}

__kernel void shade_pixels_mapped(__global const float4 *gb_normal, __global const float4 *gb_pos,
                                  __global const int *gb_obj,
                                  __global const Material *materials,
                                  __global const Light *lights, const float4 ambient,
                                  __global const ShadowFace *faces, __global const float *atlas,
                                  const int width, __global const float4 *maps,
                                  __global float4 *out)
{
    const int i = get_global_id(0);
    const int obj = gb_obj[i];
    if (obj == NO_OBJECT)
        return;
    const Material m = mapped_material(TINTED(materials[obj], out, i), maps[2 * i],
                                       maps[2 * i + 1]);
    const float3 c = shade_point(gb_pos[i].xyz, gb_normal[i].xyz, m, lights, ambient.xyz,
                                 faces, atlas, ROTATION(i % width, i / width));
    out[i] = (float4)(c, 1.0f);
}

#if SCALAR_SHADING
/* encode_rgb and store_rgb8 of lane j's colour in col into pixel i of out_u8 */
#define STORE_LANE(col, j, i, srgb, out_u8)                                                 \
    do {                                                                                    \
        float e_[3];                                                                        \
        for (int q_ = 0; q_ < 3; ++q_) {                                                    \
            const float c_ = (col)[q_ * SHADE_LANES + (j)];                                 \
            e_[q_] = f_clamp((srgb) ? srgb_encode(c_) : c_, 0.0f, 1.0f);                    \
            (out_u8)[3 * (i) + q_] = (uchar)f_rint(e_[q_] * 255.0f);                        \
        }                                                                                   \
    } while (0)
#endif

/* shade_visible: a pixel a work-item.  With SCALAR_SHADING, work-item g a run of a row's
 * pixels (LANE_RUN), as shade_pixels: each pixel's surface is found a pixel at a time
 * (visible_surface: its triangle's loads are its own); a run of one object's surfaces is
 * then lit by shade_run and encoded in a vectorised loop; a run with background or an
 * object's edge in it, or over two faces of a light's cube of shadow maps, a pixel at a
 * time (shade_point), from the same surfaces.  The same bytes either way. */
__kernel void shade_visible(__global const uint *vis_id, __global const TriSetup *tris,
                            __global const uint4 *src_tris, __global const float4 *eye_pos,
                            __global const float4 *eye_nrm, __global const Material *materials,
                            __global const Light *lights, const float4 ambient,
                            __global const ShadowFace *faces, __global const float *atlas,
                            const float4 background, const int srgb, const int width,
                            __global uchar *out_u8)
{
#if SCALAR_SHADING
    LANE_RUN(width);
    float pn[6 * SHADE_LANES], col[3 * SHADE_LANES];
    int obj[SHADE_LANES];
    int same = -1;
#if PREFETCH_AHEAD
    /* the launch's last pixel (its rows'), for prefetch_surfaces */
    const int end = (int)((get_global_offset(0) + get_global_size(0)) / chunks) * width;
#endif
#pragma clang loop vectorize(disable)
    for (int j = 0; j < n; ++j) {
#if PREFETCH_AHEAD
        prefetch_surfaces(vis_id, tris, src_tris, eye_pos, eye_nrm, first + j, end);
#endif
        const uint id = vis_id[first + j];
        obj[j] = NO_OBJECT;
        if (id != NO_TRIANGLE) {
            const Surface v = visible_surface(tris[id], src_tris, eye_pos, eye_nrm, x0 + j, y);
            pn[j] = v.pos.x;
            pn[SHADE_LANES + j] = v.pos.y;
            pn[2 * SHADE_LANES + j] = v.pos.z;
            pn[3 * SHADE_LANES + j] = v.normal.x;
            pn[4 * SHADE_LANES + j] = v.normal.y;
            pn[5 * SHADE_LANES + j] = v.normal.z;
            obj[j] = (int)v.src.w;
        }
        same = j == 0 ? obj[j] : (obj[j] == same ? same : NO_OBJECT);
    }
#if VERTEX_TINT
    /* (shade.cl built for a tinted frame's shade_pixels: shade_visible, which takes no
     * tint, is not launched there, but is built; its lanes tinted by ones) */
    float tn[3 * SHADE_LANES];
    for (int q = 0; q < 3 * SHADE_LANES; ++q)
        tn[q] = 1.0f;
#else
    const float *tn = col; /* (unread) */
#endif
    if (same == NO_OBJECT
        || !shade_run(pn, tn, n, (__global const float *)(materials + same), lights, ambient,
                      faces, atlas, col)) {
        /* background, an edge, a cube's faces differing: a pixel at a time */
#pragma clang loop vectorize(disable)
        for (int j = 0; j < n; ++j) {
            float3 c = background.xyz;
            if (obj[j] != NO_OBJECT)
                c = f_clamp3(shade_point((float3)(pn[j], pn[SHADE_LANES + j],
                                                  pn[2 * SHADE_LANES + j]),
                                         (float3)(pn[3 * SHADE_LANES + j],
                                                  pn[4 * SHADE_LANES + j],
                                                  pn[5 * SHADE_LANES + j]),
                                         materials[obj[j]], lights, ambient.xyz, faces,
                                         atlas, ROTATION(x0 + j, y)),
                             0.0f, 1.0f);
            store_rgb8(encode_rgb(c, srgb), first + j, out_u8);
        }
        return;
    }
    /* (shade_point's colour is clamped already: clamping it again, as the kernel below
     * does, changes nothing) */
#pragma clang loop vectorize(assume_safety) vectorize_width(SHADE_LANES) interleave_count(1)
    for (int j = 0; j < n; ++j)
        STORE_LANE(col, j, first + j, srgb, out_u8);
#else
    const int i = get_global_id(0);
    PREFETCH_SURFACES(vis_id, tris, src_tris, eye_pos, eye_nrm, i);
    const uint id = vis_id[i];
    float3 c = background.xyz;
    if (id != NO_TRIANGLE) {
        const Surface v = visible_surface(tris[id], src_tris, eye_pos, eye_nrm, i % width,
                                          i / width);
        c = f_clamp3(shade_point(v.pos, v.normal, materials[v.src.w], lights, ambient.xyz,
                                 faces, atlas, ROTATION(i % width, i / width)), 0.0f, 1.0f);
    }
    store_rgb8(encode_rgb(c, srgb), i, out_u8);
#endif
}

__kernel void light_vertices(__global const float4 *eye_pos, __global const float4 *eye_nrm,
                             __global const uint *vertex_obj,
                             __global const Material *materials, __global const Light *lights,
                             const float4 ambient, __global const ShadowFace *faces,
                             __global const float *atlas, const uint count,
                             __global float4 *out)
{
    const uint i = get_global_id(0);
    if (i >= count)
        return;
    float3 n = eye_nrm[i].xyz;
    const float nl = length(n);
    n = (nl > 1e-20f && isfinite(nl)) ? n / nl : (float3)(0.0f, 0.0f, 1.0f);
    const float3 c = shade_point(eye_pos[i].xyz, n, TINTED(materials[vertex_obj[i]], out, i),
                                 lights, ambient.xyz, faces, atlas, ROTATION((int)i, 0));
    out[i] = (float4)(c, 1.0f);
}

__kernel void light_faces(__global const uint4 *tris, __global const float4 *eye_pos,
                          __global const Material *materials, __global const Light *lights,
                          const float4 ambient, __global const ShadowFace *faces,
                          __global const float *atlas, const uint count,
                          __global float4 *out)
{
    const uint i = get_global_id(0);
    if (i >= count)
        return;
    const uint4 t = tris[i];
    const float3 a = eye_pos[t.x].xyz, b = eye_pos[t.y].xyz, c = eye_pos[t.z].xyz;
    const float3 centroid = (a + b + c) / 3.0f;
    float3 n = cross(b - a, c - a);
    const float nl = length(n);
    n = (nl > 0.0f) ? n / nl : (float3)(0.0f, 0.0f, 1.0f);
    /* two-sided, as per-pixel shading is: light the side the eye sees */
    if (dot(n, -centroid) < 0.0f)
        n = -n;
    const float3 col = shade_point(centroid, n, TINTED(materials[t.w], out, i), lights,
                                   ambient.xyz, faces, atlas, ROTATION((int)i, 0));
    out[i] = (float4)(col, 1.0f);
}
