// field.glsl: the node field's math for every shader, the GLSL twin of render/core/field_spec.h
// (the C spec; its header comment derives the formulas). tests/test_rc_field_glsl.c evaluates
// both at the same random points and compares them, so a change here that is not made there
// (or the reverse) fails a test.
//
// A node has centre p, support radius R and strength s. With u = |x - p|^2 / R^2 and
// q = 1 - u (q > 0 inside the support):
//   K = s q^2,  dK/du = -2 s q,  grad K = -4 s q (x - p) / R^2,
//   along a ray x = o + t d (|d| = 1, c the centre's projection, w = t - c): dK/dt = -4 s q w / R^2.
// With B = sum K and A = sum K^2: classic S = B; bounded S^ = A / B (0 where B = 0).
// The shaders work on q because along a ray q = alpha - w^2 / R^2 with alpha = 1 - b^2 / R^2
// (b the ray's distance from p) is a cheap quadratic in t; u = 1 - q.

// One node as the GPU sees it: render/core/nodeset.h's core_node (32 bytes, asserted there).
struct rc_node_gpu {
    vec4 pr; // centre, support radius R
    vec4 sa; // strength s, attribute, ball radius (written by the ray caster), 0
};

// K from q = 1 - r^2 / R^2, for q > 0 (callers test the support).
float fs_kernel_q(float q, float s)
{
    return s * q * q;
}

// K at u = r^2 / R^2 (0 outside the support), as field_spec.h's fs_kernel.
float fs_kernel(float u, float s)
{
    return u < 1.0 ? fs_kernel_q(1.0 - u, s) : 0.0;
}

// dK/du at u (0 outside), as fs_kernel_slope.
float fs_kernel_slope(float u, float s)
{
    return u < 1.0 ? -2.0 * s * (1.0 - u) : 0.0;
}

// dK/dt along a ray at w = t - c, from q and 1 / R^2 (q > 0).
float fs_kernel_dt(float q, float w, float ir2, float s)
{
    return -4.0 * s * q * w * ir2;
}

// grad K at r = x - p, from q and 1 / R^2 (q > 0).
vec3 fs_kernel_grad(vec3 r, float q, float ir2, float s)
{
    return (-4.0 * s * q * ir2) * r;
}

// The bounded field from the sums B = sum K, A = sum K^2; 0 where B = 0.
float fs_bounded(float a, float b)
{
    return b > 0.0 ? a / b : 0.0;
}

// The field from the sums: classic B, bounded A / B.
float fs_value(bool classic, float a, float b)
{
    return classic ? b : fs_bounded(a, b);
}

// A derivative of the field (along a direction, or one gradient component) from the sums
// and their derivatives da = 2 sum K dK, db = sum dK; as fs_slope.
float fs_slope(bool classic, float a, float b, float da, float db)
{
    if (classic)
        return db;
    if (!(b > 0.0))
        return 0.0;
    return (da - a / b * db) / b;
}

// The field's gradient from the sums: gb = sum grad K, ga = sum K grad K (grad A = 2 ga).
vec3 fs_gradient(bool classic, float a, float b, vec3 ga, vec3 gb)
{
    if (classic)
        return gb;
    return b > 0.0 ? (2.0 * b * ga - a * gb) / (b * b) : vec3(0.0);
}

// One node's share of g (bounded: g = A - T B = sum K (K - T), the sign of S^ - T where
// B > 0; classic: g = S - T, share K), as fs_excess_term.
float fs_excess_term(bool classic, float k, float T)
{
    return classic ? k : k * (k - T);
}

// Radius of a lone node's iso-ball {K >= T}, as fs_iso_radius.
float fs_iso_radius(float R, float s, float T)
{
    if (!(T < s) || !(R > 0.0))
        return 0.0;
    if (T <= 0.0)
        return R;
    return R * sqrt(1.0 - sqrt(T / s));
}

// ---- anisotropic kernels (field_spec.h's fs_aniso_*) ----
// A node with matrix G (symmetric, units 1/m) has u = |G (x - p)|^2 in place of r^2 / R^2;
// the sphere is G = I/R. The ray caster stores G as two vec4s, g0 = (xx, xy, xz, yy) and
// g1 = (yz, zz, rho^2, s) (rho^2: the iso-ellipsoid's u, s: the node's strength, the same
// float as sa.x, so that the gather reads one texel fewer per kept term; the solver's length
// scale is the node's pr.w, the radius of the sphere around the support, as R is the
// sphere's).

// G v.
vec3 fs_aniso_apply(vec4 g0, vec4 g1, vec3 v)
{
    return vec3(dot(g0.xyz, v), dot(vec3(g0.y, g0.w, g1.x), v), dot(vec3(g0.z, g1.x, g1.y), v));
}

// grad K at x from gv = G (x - p) and q = 1 - |gv|^2 > 0: dK/du grad u = -2 s q 2 G gv.
vec3 fs_kernel_grad_aniso(vec4 g0, vec4 g1, vec3 gv, float q, float s)
{
    return (-4.0 * s * q) * fs_aniso_apply(g0, g1, gv);
}

// The term's quadratic along o + t d (|d| = 1), op = p - o: u(t) = umin + a (t - c)^2 with
// a = |G d|^2, c = (G d).(G op) / a and umin = |G op - c G d|^2 (the vector form: nothing
// cancels in the subtraction of two squares). The sphere's (c, alpha = 1 - umin, 1/R^2)
// is (c, 1 - umin, a).
void fs_aniso_ray(vec4 g0, vec4 g1, vec3 op, vec3 d, out float c, out float umin, out float a)
{
    vec3 gd = fs_aniso_apply(g0, g1, d), gv = fs_aniso_apply(g0, g1, op);
    a = dot(gd, gd);
    c = dot(gd, gv) / a;
    vec3 w = gv - c * gd;
    umin = dot(w, w);
}
