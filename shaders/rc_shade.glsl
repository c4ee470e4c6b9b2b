// rc_shade.glsl: the shading of the ray caster's hit and the field at a point, over a
// node's terms (the kept terms of the hit's segment, rc_solve.glsl's terms_keep, or the
// node's whole list). Included after rc_solve.glsl by rc_cast.frag and rc_pixel.comp;
// expects, from the stage, the outputs o_colour, o_t, o_normal. docs/raycast.md, "Shading
// the hit".

// Adds node j's share at x to shade()'s sums: B, A, sum grad K, sum K grad K, sum K attr.
void shade_term(uint j, vec3 x, inout float B, inout float A, inout vec3 gK, inout vec3 gKK,
                inout float wattr)
{
    vec4 pr = NODE_PR(j);
    vec3 r = x - pr.xyz;
#if RC_ANISO
    if (!(dot(r, r) < pr.w * pr.w))
        return; // outside the sphere around the support: no matrix to read
    vec4 g0 = NODE_G0(j), g1 = NODE_G1(j);
    vec3 gv = fs_aniso_apply(g0, g1, r);
    float q = 1.0 - dot(gv, gv);
    if (q <= 0.0)
        return;
    vec2 sa = NODE_SA(j).xy; // strength, attribute
    float K = fs_kernel_q(q, sa.x);
    vec3 gk = fs_kernel_grad_aniso(g0, g1, gv, q, sa.x);
#else
    float ir2 = 1.0 / (pr.w * pr.w);
    float q = 1.0 - dot(r, r) * ir2;
    if (q <= 0.0)
        return;
    vec2 sa = NODE_SA(j).xy; // strength, attribute
    float K = fs_kernel_q(q, sa.x);
    vec3 gk = fs_kernel_grad(r, q, ir2, sa.x);
#endif
    B += K;
    A += K * K;
    gK += gk;
    gKK += K * gk;
    wattr += K * sa.y;
}

// Whether x lies in the fluid (g >= 0, the solvers' side), over the node's whole list: exact
// wherever x lies in that node's ball (the list holds every support that reaches it).
bool inside_at(vec3 x)
{
    float A = 0.0, B = 0.0, wattr = 0.0;
    vec3 gK = vec3(0.0), gKK = vec3(0.0); // not read: the compiler drops them
    for (uint k = 0u; k < list_cnt; k++)
        shade_term(LIST_AT(list_off + k), x, B, A, gK, gKK, wattr);
#if RC_CLASSIC
    return B - T >= 0.0;
#else
    return B > 0.0 && A - T * B >= 0.0;
#endif
}

void shade(vec3 x, float t)
{
    // Analytic gradient (3-D): grad S^ = (2 B sum K grad K - A sum grad K) / B^2,
    // grad K = -4 s q (x - p) / R^2. The outward normal is -grad / |grad|. Over the terms
    // terms_keep() kept (the hit segment's: every node whose support holds x, in the list's
    // order), else over the whole list: the same sums (docs/raycast.md, "Shading the hit").
    float A = 0.0, B = 0.0, wattr = 0.0;
    vec3 gK = vec3(0.0), gKK = vec3(0.0);
    if (kept_n >= 0) {
        for (int k = 0; k < kept_n; k++)
            shade_term(term_node[kept_base + k], x, B, A, gK, gKK, wattr);
    } else {
        for (uint k = 0u; k < list_cnt; k++)
            shade_term(LIST_AT(list_off + k), x, B, A, gK, gKK, wattr);
    }
#if RC_AMBIENT == 1
    // Ambient only: the grid's own gradient (central differences, half a voxel each side).
    {
        vec3 hh = 0.5 / (u_amb_inv * u_amb_res);
        vec2 a0 = texture(u_ambient, (x - u_amb_lo) * u_amb_inv).rg;
        B = a0.x;
        A = a0.y;
        vec3 gB, gA;
        for (int ax = 0; ax < 3; ax++) {
            vec3 e = vec3(0.0);
            e[ax] = hh[ax];
            vec2 dp = texture(u_ambient, (x + e - u_amb_lo) * u_amb_inv).rg;
            vec2 dm = texture(u_ambient, (x - e - u_amb_lo) * u_amb_inv).rg;
            gB[ax] = (dp.x - dm.x) / (2.0 * hh[ax]);
            gA[ax] = (dp.y - dm.y) / (2.0 * hh[ax]);
        }
        gK = gB;
        gKK = 0.5 * gA; // grad A = 2 sum K grad K
    }
#endif
    vec3 grad = fs_gradient(RC_CLASSIC != 0, A, B, gKK, gK);
    float gl = length(grad);
    vec3 n = gl > 0.0 ? -grad / gl : -ray_d;
    if (ray_lo > 0.0 && t == ray_lo)
        n = ray_face_n; // a hit on the clip box's wall (rc_ray.glsl): the wall's normal
    o_normal = vec4(n, B > 0.0 ? wattr / B : 0.0); // w: the attribute, for the compositing
    o_t = t;

    vec3 v = -ray_d;
    vec3 l = normalize(vec3(0.35, 0.8, 0.5));
    vec3 hv = normalize(l + v);
    float ndl = max(dot(n, l), 0.0);
    vec3 col;
    if (u_shading == 3) {
        col = n * 0.5 + 0.5;
    } else if (u_shading == 1) {
        col = vec3(0.8) * (0.25 + 0.75 * ndl);
    } else {
        vec3 base = vec3(0.10, 0.38, 0.75);
        if (u_shading == 2) {
            float a = B > 0.0 ? wattr / B : 0.0;
            float span = u_attr_range.y - u_attr_range.x;
            float z = span > 0.0 ? clamp((a - u_attr_range.x) / span, 0.0, 1.0) : 0.5;
            base = mix(vec3(0.10, 0.25, 0.85), vec3(0.95, 0.30, 0.10), z);
        }
        float spec = pow(max(dot(n, hv), 0.0), 64.0);
        float fres = pow(1.0 - max(dot(n, v), 0.0), 5.0);
        col = base * (0.2 + 0.8 * ndl) + vec3(0.9) * spec + vec3(0.25, 0.35, 0.45) * fres;
    }
    o_colour = vec4(clamp(col, 0.0, 1.0), 1.0);
}
