/* clshade.h — the structs and constants every clshade kernel exchanges.
 *
 * Kernel ABI version 4 (CHANGELOG.md).  Every struct is built from 16-byte vectors only, so
 * its size and member offsets are the same on every OpenCL device and in the numpy
 * structured dtypes that mirror it (clshade/gpu/structs.py; tests/test_structs.py checks both
 * against the device).
 *
 * Coordinate conventions
 *   eye space     right-handed, camera at the origin looking down -z, +y up (as OpenGL).
 *   clip space    reversed-Z: z_ndc = z/w is 1 on the near plane and 0 on the far plane
 *                 (perspective and orthographic alike).  Reversed float depth keeps precision
 *                 at far/near ratios of 10^6 (Reed 2015, "Depth Precision Visualized").
 *   screen space  pixel (0,0) is the top-left pixel; y grows downwards; pixel centres are
 *                 at (x + 0.5, y + 0.5).  Vertex positions are snapped to 1/256 pixel
 *                 (SUBPIXEL_BITS) and edge functions are evaluated exactly in 64-bit integers.
 */
#ifndef CLSHADE_H
#define CLSHADE_H

#define CLSHADE_ABI_VERSION 4

#ifndef CLSHADE_LIBRARY_MATH
#define CLSHADE_LIBRARY_MATH 0
#endif

#define SUBPIXEL_BITS 8
#define SUBPIXEL_ONE (1 << SUBPIXEL_BITS)
#define SUBPIXEL_HALF (1 << (SUBPIXEL_BITS - 1))

/* The rasteriser's screen tiles are TILE_SIZE x TILE_SIZE pixels, 4, 8 (the default) or 16:
 * one row of a tile is one TILE_SIZE-wide vector in the fine raster (raster.cl). */
#ifndef TILE_SIZE
#define TILE_SIZE 8
#endif
#if TILE_SIZE == 4
#define TILE_SHIFT 2
#elif TILE_SIZE == 8
#define TILE_SHIFT 3
#elif TILE_SIZE == 16
#define TILE_SHIFT 4
#else
#error "TILE_SIZE must be 4, 8 or 16"
#endif

/* No triangle at this pixel (visibility buffer) / no object (G-buffer). */
#define NO_TRIANGLE 0xffffffffu
#define NO_OBJECT (-1)

/* Light kinds (Light.kind.x). */
#define LIGHT_DIRECTIONAL 0
#define LIGHT_POINT 1
#define LIGHT_SPOT 2

/* Face culling (setup.cl's cull argument). */
#define CULL_NONE 0
#define CULL_BACK 1
#define CULL_FRONT 2

/* TriSetup.xy2f.w flag bits. */
#define TRI_BACKFACING 1

/* A light, in eye space.  144 bytes. */
typedef struct {
    float4 position;    /* xyz: eye-space position (point, spot); w = 1 */
    float4 direction;   /* xyz: unit vector, the way the light travels (directional) or the
                           spot axis (spot), eye space; w = 0 */
    float4 ambient;     /* rgb; a unused */
    float4 diffuse;     /* rgb */
    float4 specular;    /* rgb */
    float4 attenuation; /* x, y, z: constant, linear, quadratic coefficients; w unused */
    float4 spot;        /* x: cos(inner cone), y: cos(outer cone); zw unused */
    float4 shadow;      /* x: constant depth bias, y: slope-scaled bias, z: normal offset (all in
                           shadow-map texels); w: light size for PCSS (world units for perspective
                           maps, tan of the angular diameter for orthographic ones) */
    int4 kind;          /* x: LIGHT_*; y: index of its first ShadowFace; z: number of faces
                           (0: casts no shadow, 1, or 6 for a cube); w reserved (0) */
} Light;

/* A material (per object).  80 bytes. */
typedef struct {
    float4 ambient;   /* rgb */
    float4 diffuse;   /* rgb */
    float4 specular;  /* rgb */
    float4 emission;  /* rgb */
    float4 params;    /* x: shininess (Phong exponent, >= 0); y: 1 if the object receives shadows,
                         0 if not; zw reserved */
} Material;

/* A row-major 4x4 matrix as four float4 rows.  64 bytes, the layout of a float16, but
 * 16-byte aligned and never a 16-wide vector (Oclgrind's uninitialised-value check
 * misreads float16 lanes; float4 rows cost nothing on any device). */
typedef struct {
    float4 r[4];
} Mat4;

/* Per-object transforms for the vertex stage.  128 bytes. */
typedef struct {
    Mat4 modelview;     /* model -> eye */
    Mat4 normal;        /* upper 3x3 is the inverse-transpose of modelview's */
} ObjectXform;

/* Per-object motion over a frame's exposure, for velocity.cl.  128 bytes. */
typedef struct {
    Mat4 clip_start;     /* model -> clip at the start of the exposure */
    Mat4 clip_end;       /* ... at its end (the camera's projection x view x model then) */
} ObjectMotion;

/* One face of a light's shadow map.  160 bytes.  Maps are float z_ndc (reversed: 1 near,
 * 0 far; -1 where nothing was drawn) stored row-major, one after another, in one atlas. */
typedef struct {
    Mat4 eye_to_clip;     /* camera eye space -> this face's clip space */
    int4 map;             /* x: index of its first texel in the atlas, y: width, z: height,
                             w: 1 if orthographic, 0 if perspective */
    float4 range;         /* x: near, y: far (the face's linear depth range); z: world size of a
                             texel, per unit of depth (perspective) or absolute (orthographic) */
    Mat4 plane_to_clip;   /* the inverse transpose of eye_to_clip: takes an eye-space plane
                             (a, b, c, d), a x + b y + c z + d = 0, to the face's clip space */
} ShadowFace;

/* One rasterisable triangle after clipping and setup.  128 bytes.
 * Vertices are ordered so that the signed area in screen space is positive. */
typedef struct {
    int4 xy01;     /* x0, y0, x1, y1: snapped screen positions, 1/256 pixel units */
    int4 xy2f;     /* x2, y2, index of the source triangle, flags (TRI_*) */
    int4 bbox;     /* covered pixel range: xmin, ymin, xmax, ymax (inclusive, on screen) */
    float4 depth;  /* x, y, z: z_ndc of the three vertices (reversed, 1 = near); w: 1/area */
    float4 invw;   /* x, y, z: 1/w_clip of the three vertices; w unused */
    float4 bary0;  /* xyz: barycentric coordinates of vertex 0 in the source triangle */
    float4 bary1;  /* ... of vertex 1 */
    float4 bary2;  /* ... of vertex 2 */
} TriSetup;

/* Maths the kernels inline.  A CPU driver may link its builtin library in a form it cannot
 * inline: pocl-binary-distribution 3.0 builds it for skylake-avx512 and the kernels for the
 * host CPU, and where LLVM names the host otherwise (rocketlake, which lacks CLWB) it will
 * not inline across the differing target features, so every dot(), fmax() or floor() stays
 * a call and no loop over work-items with a call in it is vectorised (shading ran 1.5-2x
 * slower, the fine raster 1.5x).  The f_ functions below are the same operations as
 * arithmetic and clang's builtins, which become instructions on any target; other
 * compilers get the OpenCL builtins.  CLSHADE_LIBRARY_MATH=1 takes the OpenCL builtins for
 * sqrt, floor, rint, fmax, fmin and a long's abs under clang too: Oclgrind has no LLVM
 * intrinsics for them (clshade/gpu/programs.py sets it there). */
#if defined(__clang__) && !CLSHADE_LIBRARY_MATH
#define f_sqrt(x) __builtin_sqrtf(x)
#define f_floor(x) __builtin_floorf(x)
#define f_fmax(a, b) __builtin_fmaxf(a, b)
#define f_fmin(a, b) __builtin_fminf(a, b)
#define f_rint(x) __builtin_rintf(x)
#define l_abs(x) ((x) < 0L ? (ulong)(-(x)) : (ulong)(x)) /* |x| of a long, as a ulong */
#else
#define f_sqrt(x) sqrt(x)
#define f_floor(x) floor(x)
#define f_fmax(a, b) fmax(a, b)
#define f_fmin(a, b) fmin(a, b)
#define f_rint(x) rint(x)
#define l_abs(x) abs(x)
#endif
/* An inline function the compiler must inline: PoCL kept setup's record builder a call that
 * returned its 128-byte record through the stack, where reading it back stalled (the
 * stores were narrower than the loads), and kept the shading kernels' visible_surface,
 * shade_point, shadow_visibility, spec_pow and encode_rgb calls, passing their Light and
 * Material structs through the stack (shade_visible some 7 % slower so, in runs of one
 * process alternating the two builds).  CLSHADE_FORCED_INLINE=0 leaves it to the compiler
 * (Oclgrind, which cannot run the noalias scopes LLVM adds where it inlines a function
 * taking pointers). */
#ifndef CLSHADE_FORCED_INLINE
#define CLSHADE_FORCED_INLINE 1
#endif
#if defined(__clang__) && CLSHADE_FORCED_INLINE
#define CLSHADE_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define CLSHADE_ALWAYS_INLINE inline
#endif
/* min and max of ints as comparisons (the builtins are calls under pocl 3.0, as above: a
 * triangle's setup with twelve of them stayed scalar) */
inline int i_min(const int a, const int b) { return a < b ? a : b; }
inline int i_max(const int a, const int b) { return a > b ? a : b; }
/* |x| by its sign bit (as fabs) */
inline float f_fabs(const float x) { return as_float(as_int(x) & 0x7fffffff); }

inline float f_clamp(const float x, const float lo, const float hi)
{
    return f_fmin(f_fmax(x, lo), hi);
}

inline float3 f_clamp3(const float3 v, const float lo, const float hi)
{
    return (float3)(f_clamp(v.x, lo, hi), f_clamp(v.y, lo, hi), f_clamp(v.z, lo, hi));
}

/* x + (y - x) a, as mix() */
inline float f_mix(const float x, const float y, const float a) { return x + (y - x) * a; }
inline float3 f_mix3(const float3 x, const float3 y, const float a) { return x + (y - x) * a; }
/* smoothstep(): 0 below e0, 1 above e1, 3t^2 - 2t^3 between (e0 < e1) */
inline float f_smoothstep(const float e0, const float e1, const float x)
{
    const float t = f_clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

inline float dot2(const float2 a, const float2 b) { return a.x * b.x + a.y * b.y; }
inline float dot3(const float3 a, const float3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline float dot4(const float4 a, const float4 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
inline float length2(const float2 v) { return f_sqrt(dot2(v, v)); }
inline float length3(const float3 v) { return f_sqrt(dot3(v, v)); }
inline float3 cross3(const float3 a, const float3 b)
{
    return (float3)(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
/* |v|; the builtin's scaled length() (a call, maybe) only where |v|^2 leaves float's range */
inline float length3_safe(const float3 v)
{
    const float l = length3(v);
    return (l > 1e-18f && l < 1e18f) ? l : length(v);
}
/* v / |v|; v must not be zero (nor so small or large that |v|^2 leaves float's range) */
inline float3 normalize3(const float3 v) { return v / length3(v); }

#if defined(__clang__)
/* log2(x) for normal x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)), and
 * log2(m) = 2 atanh(t) / ln 2 with t = (m - 1) / (m + 1), |t| < 0.172, whose series to t^9
 * leaves under 1e-9; a few ulp in all (float rounding). */
inline float f_log2(const float x)
{
    const int bits = as_int(x);
    int e = ((bits >> 23) & 0xff) - 127;
    float m = as_float((bits & 0x007fffff) | 0x3f800000); /* [1, 2) */
    if (m > 1.41421356f) {
        m *= 0.5f;
        e += 1;
    }
    const float t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
    const float p = 1.0f + t2 * (1.0f / 3.0f + t2 * (0.2f + t2 * (1.0f / 7.0f + t2 / 9.0f)));
    return (float)e + t * p * 2.88539008f; /* 2 / ln 2 */
}

/* 2^y: 2^n (n = y rounded) times e^(f ln 2), f = y - n in [-1/2, 1/2], by its Taylor series to
 * degree 7 (under 6e-9 left); results below 2^-126 are 0 (no denormals). */
inline float f_exp2(const float y)
{
    if (y < -126.0f)
        return 0.0f;
    if (y > 127.0f)
        return INFINITY;
    const float n = f_floor(y + 0.5f);
    const float u = (y - n) * 0.693147181f;
    const float p = 1.0f + u * (1.0f + u * (0.5f + u * (1.0f / 6.0f + u * (1.0f / 24.0f
                    + u * (1.0f / 120.0f + u * (1.0f / 720.0f + u * (1.0f / 5040.0f)))))));
    return p * as_float(((int)n + 127) << 23);
}
#else
#define f_log2(x) log2(x)
#define f_exp2(x) exp2(x)
#endif

/* Sample coordinates (x right, y down) of clip-space point c on a width x height grid; w is
 * clamped to a small positive value, so a point behind the eye still gives finite numbers. */
inline float2 clip_to_samples(const float4 c, const int width, const int height)
{
    const float w = f_fmax(c.w, 1e-6f);
    return (float2)((c.x / w * 0.5f + 0.5f) * (float)width,
                    (0.5f - c.y / w * 0.5f) * (float)height);
}

/* v shortened to at most vmax; a non-finite length gives 0. */
inline float2 clamp_length(const float2 v, const float vmax)
{
    const float l = length(v);
    if (!isfinite(l))
        return (float2)(0.0f);
    return l > vmax ? v * (vmax / l) : v;
}

/* Row-major 4x4 matrix times column vector. */
inline float4 mat4_mul(const Mat4 m, const float4 v)
{
    return (float4)(dot4(m.r[0], v), dot4(m.r[1], v), dot4(m.r[2], v), dot4(m.r[3], v));
}

#endif
