// rc_compose.frag: the compositing pass of the ray caster (render/raycast/rc_compose.c has
// the essay). One full-screen pass per frame reads what the cast wrote per pixel (hit t,
// normal, attribute in the normal's w, and for the water preset the t where the ray last
// leaves the fluid), intersects the same view ray with the static scene (floor, tank,
// obstacle boxes and spheres) analytically, and composes back to front with every depth
// compared along that one ray: the fluid's t from the cast and the solids' t from here are
// the same parameter, so occlusion is exact per pixel in both directions.
//
// One program per look (rc_compose.c compiles each on first use): SHADING (rc_shading),
// SCENE (0 none, 1 floor and obstacles, 2 with the tank too) and LEGEND (0 or 1) are
// compile-time constants, so a program holds only the code its look runs. llvmpipe runs a
// fragment shader on blocks of pixels under a mask and, measured, pays for the code behind
// a uniform branch it does not take; with one program for every look each pixel paid for
// all of them. The arithmetic that runs is the same, in the same order, so the pixels are.
//
// FLUID 0 is the program of the screen's tiles that list no ball (rc_compose.c draws the
// screen as runs of tiles): no ray there meets the fluid, so the cast left t = 0 and this
// program leaves out the fluid's fetches and shading; the sky, the solids, the tank and the
// legend are the same code as FLUID 1's, so those pixels are the same. SHAPES 0 leaves out
// the obstacles' loop where the scene has none: a loop's body runs once under an empty mask
// even when no pixel enters it (about a quarter of the bare program's time, measured).
#if !defined(SHADING) || !defined(FLUID) || !defined(SHAPES)
#error "SHADING, SCENE, LEGEND, FLUID and SHAPES come from rc_compose.c"
#endif
layout(binding = 0) uniform sampler2D u_t;
layout(binding = 1) uniform sampler2D u_nrm;
layout(binding = 2) uniform sampler2D u_exit;
layout(binding = 3) uniform sampler2D u_cmap;
layout(binding = 4) uniform sampler2D u_legend;

uniform vec3 u_eye;
uniform vec3 u_d0, u_dx, u_dy; // the cast's ray: D0 + px Dx + py Dy
uniform float u_height;
uniform float u_pix;           // world size of one pixel at t = 1
uniform vec2 u_attr_range;
uniform vec3 u_tmin, u_tmax;
uniform int u_clip; // the surface is clipped to [u_cmin, u_cmax] (rc_ray.glsl)
uniform vec3 u_cmin, u_cmax;
uniform int u_nshape;
uniform vec4 u_sa[64];         // box min / sphere centre, w = kind (0 box, 1 sphere)
uniform vec4 u_sb[64];         // box max / sphere radius in x
uniform int u_floor;
uniform float u_floor_y;
uniform vec4 u_floor_rect;     // xz extent: (x0, z0, x1, z1)
uniform float u_grid;          // grid step (world units)
uniform vec3 u_absorb;         // Beer-Lambert coefficients per unit length (water)
uniform ivec4 u_legend_rect;   // x, y (top-left, pixels), w, h

layout(location = 0) out vec4 o_colour;

#include "rc_palette.glsl"
#include "rc_slab.glsl"
const vec3 LIGHT = PAL_LIGHT;
const float INF = 1e30;

vec3 sky(vec3 d)
{
    float h = d.y;
    vec3 horizon = PAL_SKY_HORIZON, zenith = PAL_SKY_ZENITH, below = PAL_SKY_BELOW;
    // one pow for both halves (llvmpipe computes both arms of a select)
    bool up = h >= 0.0;
    return mix(horizon, up ? zenith : below, pow(up ? h : -h, up ? 0.6 : 0.5));
}

// Ray-box slab test: [tn, tf] and the axis of the entry face; tf < tn: miss.
vec2 box_hit(vec3 o, vec3 d, vec3 lo, vec3 hi, out int axis_n, out int axis_f)
{
    vec3 mn, mx;
    slab_ranges(o, d, lo, hi, mn, mx);
    float tn = max(max(mn.x, mn.y), mn.z), tf = min(min(mx.x, mx.y), mx.z);
    axis_n = mn.x >= mn.y && mn.x >= mn.z ? 0 : (mn.y >= mn.z ? 1 : 2);
    axis_f = mx.x <= mx.y && mx.x <= mx.z ? 0 : (mx.y <= mx.z ? 1 : 2);
    return vec2(tn, tf);
}

// 1 near an edge of the box face (axis ax) that p lies on, 0 elsewhere; w is the line width.
float edge(vec3 p, vec3 lo, vec3 hi, int ax, float w)
{
    float e = INF;
    for (int k = 0; k < 3; k++)
        if (k != ax)
            e = min(e, min(p[k] - lo[k], hi[k] - p[k]));
    return 1.0 - smoothstep(0.5 * w, w, e);
}

vec3 floor_colour(vec3 p, float t)
{
    vec2 g = p.xz / u_grid;
    vec2 fw = max(fwidth(g), vec2(1e-6));
    vec2 l = abs(fract(g - 0.5) - 0.5) / fw;
    float line = 1.0 - min(min(l.x, l.y), 1.0);
    float lit = 0.55 + 0.45 * LIGHT.y;
    return mix(PAL_FLOOR * lit, PAL_FLOOR_LINE, PAL_FLOOR_LINE_MIX * line);
}

// The nearest opaque solid: floor or obstacle. Returns its t (INF: none) and colour.
float solids(vec3 o, vec3 d, out vec3 col)
{
    float best = INF;
    col = vec3(0.0);
    if (u_floor != 0 && d.y < 0.0 && o.y > u_floor_y) {
        float t = (u_floor_y - o.y) / d.y;
        vec3 p = o + t * d;
        if (p.x >= u_floor_rect.x && p.x <= u_floor_rect.z && p.z >= u_floor_rect.y &&
            p.z <= u_floor_rect.w) {
            best = t;
            col = floor_colour(p, t);
        }
    }
#if SHAPES
    for (int i = 0; i < u_nshape; i++) {
        vec3 n;
        float t;
        if (u_sa[i].w < 0.5) {
            int an, af;
            vec2 h = box_hit(o, d, u_sa[i].xyz, u_sb[i].xyz, an, af);
            if (!(h.y >= h.x && h.x > 0.0))
                continue;
            t = h.x;
            n = vec3(0.0);
            n[an] = -sign(d[an]);
        } else {
            vec3 oc = o - u_sa[i].xyz;
            float r = u_sb[i].x;
            float b = dot(oc, d), c = dot(oc, oc) - r * r;
            float disc = b * b - c;
            if (disc < 0.0)
                continue;
            t = -b - sqrt(disc);
            if (!(t > 0.0))
                continue;
            n = (o + t * d - u_sa[i].xyz) / r;
        }
        if (t < best) {
            best = t;
            float ndl = max(dot(n, LIGHT), 0.0);
            col = vec3(0.80, 0.46, 0.30) * (0.30 + 0.70 * ndl);
        }
    }
#endif
    return best;
}

vec3 cmap(float z)
{
    return texture(u_cmap, vec2(clamp(z, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
}

// What a reflected ray sees: the floor if it goes down onto it, else the sky.
vec3 environment(vec3 p, vec3 r)
{
    if (SCENE != 0 && u_floor != 0 && r.y < 0.0 && p.y > u_floor_y) {
        float t = (u_floor_y - p.y) / r.y;
        vec3 q = p + t * r;
        if (q.x >= u_floor_rect.x && q.x <= u_floor_rect.z && q.z >= u_floor_rect.y &&
            q.z <= u_floor_rect.w)
            return PAL_FLOOR * 0.8;
    }
    return sky(r);
}

// The fluid's colour at a hit with normal n, attribute a, over what lies behind it.
vec3 fluid(vec3 p, vec3 d, vec3 n, float a, float thick, vec3 behind)
{
    vec3 v = -d;
    vec3 hv = normalize(LIGHT + v);
    float ndl = max(dot(n, LIGHT), 0.0);
    float spec = pow(max(dot(n, hv), 0.0), 64.0);
    if (SHADING == 3)
        return n * 0.5 + 0.5;
    if (SHADING == 1)
        return vec3(0.8) * (0.25 + 0.75 * ndl);
    if (SHADING == 4) {
        // Water: Beer-Lambert absorption over the path inside, Schlick's Fresnel (F0 = 0.02,
        // water against air) weighting a mirror image of the sky and the floor. The body, F0,
        // the floor's, the sky's and the far wall's colours (rc_palette.glsl) bound the coarse
        // exit's tolerance (rc_exit_tau.glsl), which reads them from the same file.
        vec3 trans = exp(-u_absorb * thick);
        vec3 body = PAL_WATER_BODY * (0.4 + 0.6 * ndl);
        vec3 through = behind * trans + body * (1.0 - trans);
        float cosv = max(dot(n, v), 0.0);
        float F = 0.02 + 0.98 * pow(1.0 - cosv, 5.0);
        vec3 refl = environment(p, reflect(d, n));
        return mix(through, refl, F) + vec3(0.9) * spec;
    }
    vec3 base = vec3(0.10, 0.38, 0.75);
    if (SHADING == 2) {
        float span = u_attr_range.y - u_attr_range.x;
        float z = span > 0.0 ? (a - u_attr_range.x) / span : 0.5;
        base = cmap(z);
        return base * (0.35 + 0.65 * ndl) + vec3(0.35) * spec;
    }
    float fres = pow(1.0 - max(dot(n, v), 0.0), 5.0);
    return base * (0.2 + 0.8 * ndl) + vec3(0.9) * spec + vec3(0.25, 0.35, 0.45) * fres;
}

void main()
{
    ivec2 ip = ivec2(gl_FragCoord.xy);
    vec2 pix = vec2(gl_FragCoord.x, u_height - gl_FragCoord.y);
    vec3 D = u_d0 + pix.x * u_dx + pix.y * u_dy;
    float dlen = length(D);
    vec3 d = D / dlen;
    vec3 o = u_eye;
#if FLUID
    float t_fl = texelFetch(u_t, ip, 0).r;
    vec4 na = texelFetch(u_nrm, ip, 0);
#endif

    vec3 col = sky(d);
    float alpha = SCENE != 0 ? 1.0 : 0.0;
    float t_op = INF;
    if (SCENE != 0) {
        vec3 sc;
        t_op = solids(o, d, sc);
        if (t_op < INF)
            col = sc;
    }
    float px = u_pix / dlen; // world size of a pixel per unit t along the normalised ray
    int an = 0, af = 0;
    vec2 th = vec2(INF, -INF);
    if (SCENE == 2) {
        th = box_hit(o, d, u_tmin, u_tmax, an, af);
        if (th.y >= max(th.x, 0.0) && th.y < t_op) { // far wall, in front of what is behind it
            vec3 p = o + th.y * d;
            float e = edge(p, u_tmin, u_tmax, af, 1.5 * px * th.y);
            col = mix(col, PAL_GLASS, PAL_FAR_GLASS_MIX);
            col = mix(col, PAL_FAR_EDGE, PAL_FAR_EDGE_MIX * e);
        }
    }
#if FLUID
    if (t_fl > 0.0 && t_fl < t_op) {
        vec3 p = o + t_fl * d;
        float thick = 0.0;
        if (SHADING == 4) {
            float t_ex = texelFetch(u_exit, ip, 0).r;
            if (u_clip != 0) { // the exit cast is not clipped: the water ends at the box's exit
                int ca, cb;
                t_ex = min(t_ex, box_hit(o, d, u_cmin, u_cmax, ca, cb).y);
            }
            thick = clamp(min(t_ex, t_op) - t_fl, 0.0, 1e6);
        }
        vec3 behind = SCENE != 0 ? col : sky(d);
        col = fluid(p, d, normalize(na.xyz), na.w, thick, behind);
        alpha = 1.0;
        t_op = t_fl;
    }
#endif
    if (SCENE == 2 && th.x > 0.0 && th.y >= th.x && th.x < t_op) {
        vec3 p = o + th.x * d; // near wall, seen from outside: faint glass with its edges
        float e = edge(p, u_tmin, u_tmax, an, 1.5 * px * th.x);
        col = mix(col, PAL_GLASS, 0.06);
        col = mix(col, vec3(0.15, 0.17, 0.20), 0.75 * e);
    }
    if (LEGEND != 0) {
        ivec2 q = ivec2(int(pix.x) - u_legend_rect.x, int(pix.y) - u_legend_rect.y);
        if (q.x >= 0 && q.y >= 0 && q.x < u_legend_rect.z && q.y < u_legend_rect.w) {
            vec4 lg = texelFetch(u_legend, q, 0);
            col = mix(col, lg.rgb, lg.a);
            alpha = max(alpha, lg.a);
        }
    }
    o_colour = vec4(clamp(col, 0.0, 1.0), alpha);
}
