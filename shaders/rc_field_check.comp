// rc_field_check.comp: tests/test_rc_field_glsl.c's probe of field.glsl. Per point: the
// bounded and the classic field with their gradients, summed over every node with
// field.glsl's functions in their 3-D form, their slopes along a fixed direction (fs_slope),
// and the 1-D functions (kernel, its slope, excess term, iso radius) at the point's w.
layout(local_size_x = 64) in;

#include "field.glsl"

layout(std430, binding = 0) readonly buffer rc_nodes_buf { rc_node_gpu nodes[]; };
layout(std430, binding = 1) readonly buffer rc_pts_buf { vec4 pts[]; };
layout(std430, binding = 2) writeonly buffer rc_out_buf { vec4 outv[]; };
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
        float ir2 = 1.0 / (pr.w * pr.w);
        float q = 1.0 - dot(r, r) * ir2;
        if (q <= 0.0)
            continue;
        float s = nodes[k].sa.x;
        float K = fs_kernel_q(q, s);
        vec3 g = fs_kernel_grad(r, q, ir2, s);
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
    outv[5u * i + 4u] = vec4(0.0);
}
