/* toon.cl — a pixel shader: cel shading in three bands and a hard highlight.
 *
 * A pixel shader defines pixel_shader(); clshade compiles it into its lighting kernels in
 * place of the Phong equation (docs/shaders.md).  It receives, in eye space, the sample's
 * position P and unit normal N, its object's Material, the scene's lights (Light[num_lights],
 * clshade.h), the global ambient light, and what light_visibility() needs for shadows; it
 * returns the colour (clamped to [0, 1] after it).
 */
#define BANDS 3.0f

float3 pixel_shader(const float3 P, const float3 N, const Material m,
                    __global const Light *lights, const int num_lights, const float3 ambient,
                    __global const ShadowFace *faces, __global const float *atlas,
                    const float rot)
{
    float3 c = m.emission.xyz + m.ambient.xyz * ambient;
    const float3 V = normalize(-P);
    for (int i = 0; i < num_lights; ++i) {
        const Light l = lights[i];
        float3 L;
        const float factor = light_at(l, P, N, &L);
        const float ndl = dot(N, L);
        if (factor <= 0.0f || ndl <= 0.0f)
            continue;
        const float vis = light_visibility(i, l, m, P, N, L, faces, atlas, rot);
        /* the diffuse term in BANDS flat steps */
        const float band = ceil(ndl * BANDS) / BANDS;
        c += factor * vis * band * m.diffuse.xyz * l.diffuse.xyz;
        /* a highlight that is either on or off */
        const float3 R = 2.0f * ndl * N - L;
        if (dot(R, V) > 0.95f)
            c += factor * vis * m.specular.xyz * l.specular.xyz;
    }
    return c;
}
