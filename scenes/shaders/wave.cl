/* wave.cl — a vertex shader: travelling waves on the ground, in time.
 *
 * A vertex shader defines vertex_shader(); clshade runs it on every vertex of every object,
 * in model space, before the model-view transform, in the camera's pass and the lights'
 * shadow passes alike (docs/shaders.md).  It may move the position and turn the normal; time
 * is the scene time of the frame in seconds, object the vertex's index in scene.objects.
 */
#define AMPLITUDE 0.15f
#define WAVENUMBER 2.0f   /* radians per unit along x */
#define SPEED 1.5f        /* units per second */

void vertex_shader(float4 *position, float4 *normal, const float time, const uint object)
{
    if (object != 0)      /* the ground is the scene's first object */
        return;
    const float phase = WAVENUMBER * ((*position).x - SPEED * time);
    (*position).y += AMPLITUDE * sin(phase);
    /* the surface y = A sin(k (x - c t)) has the normal (-A k cos(phase), 1, 0) */
    *normal = (float4)(normalize((float3)(-AMPLITUDE * WAVENUMBER * cos(phase), 1.0f, 0.0f)),
                       0.0f);
}
