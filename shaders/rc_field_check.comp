// rc_field_check.comp: tests/test_rc_field_glsl.c's probe of field.glsl. Per point: the
// bounded and the classic field with their gradients, summed over every node with
// field.glsl's functions in their 3-D form, their slopes along a fixed direction (fs_slope),
// and the 1-D functions (kernel, its slope, excess term, iso radius) at the point's w. With
// RC_ANISO the kernels are anisotropic (the sums with fs_aniso_apply, fs_kernel_grad_aniso)
// and the fifth vec4 holds one node's fs_aniso_ray coefficients along u_dir.
layout(local_size_x = 64) in;

#include "field.glsl"

layout(std430, binding = 0) readonly buffer rc_nodes_buf { rc_node_gpu nodes[]; };
layout(std430, binding = 1) readonly buffer rc_pts_buf { vec4 pts[]; };
layout(std430, binding = 2) writeonly buffer rc_out_buf { vec4 outv[]; };
#ifndef RC_ANISO
#define RC_ANISO 0
#endif
#if RC_ANISO
// the kernels' matrices as the ray caster stores them (field.glsl: g0, g1 per node)
layout(std430, binding = 3) readonly buffer rc_aniso_buf { vec4 aniso[]; };
#endif
uniform uint u_count, u_nodes;
uniform float u_threshold;
uniform vec3 u_dir;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= u_count)
        return;
    vec3 x = pts[i].xyz;
    float A = 0.0, B = 0.0;
    vec3 ga = vec3(0.0), gb = vec3(0.0);
    for (uint k = 0u; k < u_nodes; k++) {
        vec4 pr = nodes[k].pr;
        vec3 r = x - pr.xyz;
#if RC_ANISO
        vec4 g0 = aniso[2u * k], g1 = aniso[2u * k + 1u];
        vec3 gv = fs_aniso_apply(g0, g1, r);
        float q = 1.0 - dot(gv, gv);
        if (q <= 0.0)
            continue;
        float s = nodes[k].sa.x;
        float K = fs_kernel_q(q, s);
        vec3 g = fs_kernel_grad_aniso(g0, g1, gv, q, s);
#else
        float ir2 = 1.0 / (pr.w * pr.w);
        float q = 1.0 - dot(r, r) * ir2;
        if (q <= 0.0)
            continue;
        float s = nodes[k].sa.x;
        float K = fs_kernel_q(q, s);
        vec3 g = fs_kernel_grad(r, q, ir2, s);
#endif
        B += K;
        A += K * K;
        gb += g;
        ga += K * g;
    }
    outv[5u * i] = vec4(fs_value(false, A, B), fs_gradient(false, A, B, ga, gb));
    outv[5u * i + 1u] = vec4(fs_value(true, A, B), fs_gradient(true, A, B, ga, gb));
    float da = 2.0 * dot(ga, u_dir), db = dot(gb, u_dir);
    outv[5u * i + 2u] = vec4(fs_slope(false, A, B, da, db), fs_slope(true, A, B, da, db), B, A);
    float u = pts[i].w;
    rc_node_gpu n = nodes[i % u_nodes];
    float K1 = fs_kernel(u, n.sa.x);
    outv[5u * i + 3u] = vec4(K1, fs_kernel_slope(u, n.sa.x), fs_excess_term(false, K1, u_threshold),
                             fs_iso_radius(n.pr.w, n.sa.x, u_threshold));
#if RC_ANISO
    // the quadratic of node i % u_nodes along the ray x + t u_dir (fs_aniso_ray)
    uint m = i % u_nodes;
    float c, umin, a;
    fs_aniso_ray(aniso[2u * m], aniso[2u * m + 1u], nodes[m].pr.xyz - x, u_dir, c, umin, a);
    outv[5u * i + 4u] = vec4(c, umin, a, 0.0);
#else
    outv[5u * i + 4u] = vec4(0.0);
#endif
}
