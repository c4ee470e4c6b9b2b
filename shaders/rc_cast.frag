// rc_cast.frag: the ray-surface intersection of one node's box fragment (or, with
// RC_BRUTE, of a full-screen pixel against every node): the poster's path, kept beside the
// per-pixel lists (rc_pixel.comp). See render/raycast/raycast.c for the essay and
// rc_solve.glsl for the switches.
#include "field.glsl"
#include "rc_slab.glsl"
#include "rc_ray.glsl"

flat in uint v_node;
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_t;
layout(location = 2) out vec4 o_normal;

#include "rc_solve.glsl"
#include "rc_solve_safe.glsl"
#include "rc_gather.glsl"
#include "rc_segment.glsl"
#include "rc_shade.glsl"

void main()
{
    T = u_threshold;
    terms_forget();
    vec3 d = pixel_ray(gl_FragCoord.xy);
    float t0, t1, R;
#if RC_BRUTE
    // The segment through the scene's bounds (slab test).
    vec3 tmn, tmx;
    slab_ranges(u_eye, d, u_bmin, u_bmax, tmn, tmx);
    t0 = max(max(tmn.x, tmn.y), max(tmn.z, ray_lo));
    t1 = min(min(min(tmx.x, tmx.y), tmx.z), ray_hi);
    if (!(t1 > t0))
        discard;
    list_off = u_brute_range.x;
    list_cnt = u_brute_range.y;
    R = u_rmin;
#else
    uint n = v_node;
    if (!ball_segment(n, d, t0, t1))
        discard;
    R = nodes[n].pr.w; // with RC_ANISO the sphere around the support (rc_ray.glsl)
    // Software early-out: a hit of this fragment lies at or behind t0; if a nearer hit is
    // already resolved at this pixel, this fragment cannot win.
    uint best = 0xFFFFFFFFu;
    if (u_early_out != 0) {
        best = imageLoad(u_resolved, ivec2(gl_FragCoord.xy)).r;
        if (floatBitsToUint(t0) >= best)
            discard;
        if (best != 0xFFFFFFFFu)
            t1 = min(t1, uintBitsToFloat(best));
    }
    uvec2 rg = RC_RANGE(n);
    list_off = rg.x;
    list_cnt = rg.y;
#endif
    float u = solve_segment(d, t0, t1, R);
    atomicAdd(counters[0], 1u);
    atomicAdd(counters[1], uint(iters_used));
    if (loop_cap_reached())
        atomicAdd(counters[9], 1u);
#if !RC_BRUTE
    if (u == -2.0 && u_early_out != 0)
        imageAtomicMin(u_resolved, ivec2(gl_FragCoord.xy), floatBitsToUint(t0));
#endif
    if (u < 0.0)
        discard;
#if RC_REVERSE
    // the exit cast (solve_segment walked the segment from t1 back): the last crossing out
    float t = t1 - u;
    gl_FragDepth = clamp(t * u_inv_tscale, 0.0, 1.0);
    o_t = t;
    o_colour = vec4(0.0);
    o_normal = vec4(0.0);
#else
    float t = t0 + u;
#if !RC_BRUTE
    if (u_early_out != 0)
        imageAtomicMin(u_resolved, ivec2(gl_FragCoord.xy), floatBitsToUint(t));
#endif
    gl_FragDepth = clamp(t * u_inv_tscale, 0.0, 1.0);
    terms_keep(); // the segment just solved holds the hit
    shade(u_eye + t * d, t);
#endif
}
