// rc_ray.glsl: the view ray of a pixel and its segment through a node's ball, the same in
// every pass (rc_cand.frag, rc_cast.frag, rc_pixel.comp) so that every pass sees the same
// segments bit for bit. Expects field.glsl before it.
layout(std430, binding = 0) readonly buffer rc_nodes_buf { rc_node_gpu nodes[]; };

// RC_ANISO 1: every node has a kernel matrix (field.glsl's g0, g1), 2 vec4s per node in
// rc_aniso_buf (binding 9; the compute pass reads the same words through u_aniso_tex, as it
// does the nodes: rc_solve.glsl, RC_NODE_TEX). The node's pr.w is then the radius of the
// sphere around its support and sa.z that around its iso-ellipsoid (raycast's CPU side
// bins, lists and draws those spheres).
#ifndef RC_ANISO
#define RC_ANISO 0
#endif
#if RC_ANISO
#if RC_NODE_TEX
layout(binding = 4) uniform samplerBuffer u_aniso_tex;
#define NODE_G0(j) texelFetch(u_aniso_tex, int(2u * (j)))
#define NODE_G1(j) texelFetch(u_aniso_tex, int(2u * (j) + 1u))
#else
layout(std430, binding = 9) readonly buffer rc_aniso_buf { vec4 aniso[]; };
#define NODE_G0(j) aniso[2u * (j)]
#define NODE_G1(j) aniso[2u * (j) + 1u]
#endif
#endif

uniform vec3 u_eye;
uniform vec3 u_d0, u_dx, u_dy; // unnormalised ray direction D0 + px Dx + py Dy, D . forward = 1
uniform float u_height;

// The unit direction of the ray through window position fc (gl_FragCoord.xy: pixel centres
// at + 0.5), rows counted from the top as in camera.h.
vec3 pixel_ray(vec2 fc)
{
    vec2 pix = vec2(fc.x, u_height - fc.y);
    vec3 D = u_d0 + pix.x * u_dx + pix.y * u_dy;
    float dlen = length(D);
    return D / dlen;
}

// The segment [t0, t1] of the ray u_eye + t d through the ball of centre pr.xyz and radius
// rho, clipped to t >= 0 (camera.h: no near clip; the boxes are drawn with depth clamp).
// False when the ray misses the ball or the ball lies behind the eye.
bool ball_segment_of(vec4 pr, float rho, vec3 d, out float t0, out float t1)
{
    vec3 op = pr.xyz - u_eye;
    float c = dot(op, d);
    vec3 perp = op - c * d;
    float disc = rho * rho - dot(perp, perp);
    t0 = 0.0;
    t1 = 0.0;
    if (disc <= 0.0)
        return false;
    float hw = sqrt(disc);
    t0 = max(c - hw, 0.0);
    t1 = c + hw;
    return t1 > t0;
}

#if RC_ANISO
// The segment of the ray through the iso-ellipsoid {|G (x - p)|^2 <= rho^2} of node n at
// pr.xyz (matrix NODE_G0, NODE_G1; rho^2 in g1.z), inside the sphere of radius ball around it,
// clipped to t >= 0 as ball_segment_of; false when the ray misses. The ends are widened by
// what float rounding can move them: u_min = |G (p - eye) - c G d|^2 cancels |G (p - eye)|
// down to sqrt(u_min), so it carries an error of about 2 sqrt(u_min) |G (p - eye)| eps per
// rounding (4 counted, eps = 2^-23), and near the rim the half-width sqrt((rho^2 - u_min) /
// a) turns that into far more than the 1e-5 R that solve_bisect looks before an entry
// (measured: a grazing ray along a needle entered 1e-4 late and lost its pixel). A longer
// segment is still exact (its solve finds the entry as a crossing); the sphere around the
// ellipsoid caps it, so the tiles' keys (the sphere's) stay bounds.
bool ellipsoid_segment_of(vec4 pr, float ball, uint n, vec3 d, out float t0, out float t1)
{
    float s0, s1;
    t0 = 0.0;
    t1 = 0.0;
    if (!ball_segment_of(pr, ball, d, s0, s1))
        return false; // most rays miss the sphere: node n's matrix is read only after it
    vec4 g0 = NODE_G0(n), g1 = NODE_G1(n);
    vec3 op = pr.xyz - u_eye;
    float c, umin, a;
    fs_aniso_ray(g0, g1, op, d, c, umin, a);
    float du = 8.0 * 1.1920929e-7 * sqrt(umin) * length(fs_aniso_apply(g0, g1, op));
    float disc = (g1.z - umin + du) / a;
    if (!(disc > 0.0))
        return false;
    float hw = sqrt(disc);
    t0 = max(max(c - hw, s0), 0.0);
    t1 = min(c + hw, s1);
    return t1 > t0;
}
#endif

// The same for node n's ball (radius sa.z; with RC_ANISO its iso-ellipsoid), read from
// rc_nodes_buf.
bool ball_segment(uint n, vec3 d, out float t0, out float t1)
{
#if RC_ANISO
    return ellipsoid_segment_of(nodes[n].pr, nodes[n].sa.z, n, d, t0, t1);
#else
    return ball_segment_of(nodes[n].pr, nodes[n].sa.z, d, t0, t1);
#endif
}

