// rc_ray.glsl: the view ray of a pixel and its segment through a node's ball, the same in
// every pass (rc_cand.frag, rc_cast.frag, rc_pixel.comp) so that every pass sees the same
// segments bit for bit. Expects field.glsl before it.
layout(std430, binding = 0) readonly buffer rc_nodes_buf { rc_node_gpu nodes[]; };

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

// The same for node n's ball (radius sa.z), read from rc_nodes_buf.
bool ball_segment(uint n, vec3 d, out float t0, out float t1)
{
    return ball_segment_of(nodes[n].pr, nodes[n].sa.z, d, t0, t1);
}
