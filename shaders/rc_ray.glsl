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

#ifndef RC_REVERSE
#define RC_REVERSE 0
#endif

uniform vec3 u_eye;
uniform vec3 u_d0, u_dx, u_dy; // unnormalised ray direction D0 + px Dx + py Dy, D . forward = 1
uniform float u_height;

// The clip box (the tank's inside: docs/raycast-aniso.md, "The tank's walls"): with u_clip 1
// the surface drawn is {field >= T} inside [u_clip_min, u_clip_max], so every segment is cut
// to the stretch [ray_lo, ray_hi] of the pixel's ray inside the box, and a segment that
// starts at the box's entry inside the fluid has its hit there (seg_wall), on the face
// ray_face_n. The exit cast (RC_REVERSE) is not cut: the compositing ends the water's
// thickness at the box's exit instead.
uniform int u_clip;
uniform vec3 u_clip_min, u_clip_max;
float ray_lo = 0.0, ray_hi = uintBitsToFloat(0x7F800000u); // this invocation's pixel ray's
vec3 ray_face_n = vec3(0.0); // outward normal of the face the ray enters the box through
bool seg_wall = false; // the segment being solved starts at the box's entry (ray_lo > 0)

// [ray_lo, ray_hi] and ray_face_n for the unit ray u_eye + t d, t >= 0 (slab test); with the
// eye outside the box ray_lo > 0; a ray that misses it gets ray_lo > ray_hi, so every
// segment is empty.
void clip_ray(vec3 d)
{
#if !RC_REVERSE
    if (u_clip == 0)
        return;
    vec3 tn, tf;
    slab_ranges(u_eye, d, u_clip_min, u_clip_max, tn, tf);
    int k = tn.x >= tn.y ? (tn.x >= tn.z ? 0 : 2) : (tn.y >= tn.z ? 1 : 2);
    ray_lo = max(tn[k], 0.0);
    ray_hi = min(min(tf.x, tf.y), tf.z);
    ray_face_n = vec3(0.0);
    ray_face_n[k] = d[k] > 0.0 ? -1.0 : 1.0;
    if (!(ray_hi > ray_lo))
        ray_hi = -1.0;
#endif
}

// The unit direction of the ray through window position fc (gl_FragCoord.xy: pixel centres
// at + 0.5), rows counted from the top as in camera.h; sets the clip box's stretch of it.
vec3 pixel_ray(vec2 fc)
{
    vec2 pix = vec2(fc.x, u_height - fc.y);
    vec3 D = u_d0 + pix.x * u_dx + pix.y * u_dy;
    float dlen = length(D);
    vec3 d = D / dlen;
    clip_ray(d);
    return d;
}

// The segment [t0, t1] of the ray u_eye + t d through the ball of centre pr.xyz and radius
// rho, clipped to t >= 0 (camera.h: no near clip; the boxes are drawn with depth clamp) and
// to the clip box's [ray_lo, ray_hi] (pixel_ray sets it; [0, inf] without a box). False when
// the ray misses the ball or the ball lies behind the eye or outside the box.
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
    t0 = max(c - hw, ray_lo);
    t1 = min(c + hw, ray_hi);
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

