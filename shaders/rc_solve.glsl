// rc_solve.glsl: the ray-segment solvers of the ray caster, shared by the box-fragment pass
// (rc_cast.frag) and the per-pixel list pass (rc_pixel.comp); the safe solver (solve_safe)
// is rc_solve_safe.glsl, included right after it; the hit's shading is rc_shade.glsl,
// included after them; a segment's gather into the arrays below is rc_gather.glsl, right
// after them, and one segment's solve over these solvers rc_segment.glsl, after that. See
// render/raycast/raycast.c for the essay. Expects field.glsl before it.
//
// Compile-time switches, prepended by raycast.c after the #version line:
//   RC_BRUTE    0: box fragment of node v_node; 1: full-screen baseline over all nodes
//   RC_CLASSIC  0: bounded field S^ = sum K^2 / sum K; 1: classic S = sum K
//   RC_SOLVER   0: Newton from the segment entry (the poster); 1: bracketed (safe)
//   RC_ITERS    Newton iterations / refinement budget
//   RC_AMBIENT  0: terms only; 1: ambient grid only; 2: k nearest plus the ambient grid
//   RC_MAXT     size of the per-fragment compacted term arrays
//   RC_REVERSE  0: the first crossing into the fluid; 1: the exit cast of the water preset,
//               each segment searched from its far end back (the last crossing out)
//   RC_NODE_TEX 1 (the compute pass): the gather and the shading read the nodes through
//               u_node_tex; 0 (the box and brute-force fragments): from rc_nodes_buf
//
//   RC_SPLIT    1 (the default): a segment whose kept terms overflow the arrays is solved
//               in pieces (rc_segment.glsl, solve_split); 0: no list the frame reads is
//               longer than RC_MAXT (the host checks, RC_KEY_NO_SPLIT), so none can overflow
//               and the pieces' code, and the term reads' overflow path, are left out
//   RC_ANISO    1: every node's kernel has a matrix G (rc_ray.glsl): only term_geometry,
//               terms_gather and shade() read it; every bound below works on the terms'
//               (c, alpha, 1/R^2) and holds unchanged with (c, 1 - umin, |G d|^2)
//
// The ray is o + t d (|d| = 1). Along it every term is a 1-D quartic: with c the t of the
// closest approach to p and b its distance, K(t) = s (alpha - (t - c)^2 / R^2)^2, alpha =
// 1 - b^2 / R^2, while |t - c| < R sqrt(alpha). Terms are taken relative to t_ref (the
// segment start) so that c stays small and float keeps its precision.
#ifndef RC_REVERSE
#define RC_REVERSE 0
#endif
#ifndef RC_SPLIT
#define RC_SPLIT 1
#endif
layout(std430, binding = 1) readonly buffer rc_range_buf { uvec2 ranges[]; };
layout(std430, binding = 2) readonly buffer rc_index_buf { uint indices[]; };
// the same words four to an element, for the gather's aligned loads (rc_gather.glsl)
layout(std430, binding = 2) readonly buffer rc_index4_buf { uvec4 indices4[]; };
layout(std430, binding = 4) buffer rc_count_buf { uint counters[]; };
#ifndef RC_NODE_TEX
#define RC_NODE_TEX 0
#endif
// rc_range_buf as an RG32UI buffer texture in the compute pass (u_range_tex, rc_bind_frame):
// one gather for a node's range where the SSBO load loops over the lanes (as LIST_AT below)
#if RC_NODE_TEX
layout(binding = 9) uniform usamplerBuffer u_range_tex;
#define RANGE_AT(n) texelFetch(u_range_tex, int(n)).xy
#else
#define RANGE_AT(n) ranges[n]
#endif
#ifndef RC_TOUCH
#define RC_TOUCH 0
#endif
#if RC_TOUCH
// Lists on demand (rc_demand.c): each range read sets its node's bit; a node without a list
// reads (0, 0), an empty list, and the CPU casts again once it has built that list.
layout(std430, binding = 13) buffer rc_touch_buf { uint touched[]; };
uvec2 node_range(uint n)
{
    uint bit = 1u << (n & 31u);
    if ((touched[n >> 5] & bit) == 0u)
        atomicOr(touched[n >> 5], bit);
    return RANGE_AT(n);
}
#define RC_RANGE(n) node_range(n)
#else
#define RC_RANGE(n) RANGE_AT(n)
#endif
layout(r32ui, binding = 0) uniform coherent uimage2D u_resolved;
layout(binding = 1) uniform sampler3D u_ambient;
// rc_nodes_buf again, as a buffer texture of RGBA32F texels (node j: pr at 2j, sa at 2j + 1),
// bound by rc_passes.c: the node reads of the gather and of shade() in the compute pass. On
// llvmpipe an SSBO load runs a loop over the SIMD lanes with a branch per lane and per
// component; a texel fetch is one gather of the whole texel (docs/raycast.md, "The cost of
// one segment"). The fragment passes keep the SSBO: there the fetches gave normals that
// depended on the scissor bands of the brute-force pass (test_rc_picture), not understood.
layout(binding = 2) uniform samplerBuffer u_node_tex;
#if RC_NODE_TEX
#define NODE_PR(j) texelFetch(u_node_tex, int(2u * (j)))
#define NODE_SA(j) texelFetch(u_node_tex, int(2u * (j) + 1u))
#else
#define NODE_PR(j) nodes[j].pr
#define NODE_SA(j) nodes[j].sa
#endif
// rc_index_buf again, as R32UI and RGBA32UI buffer textures (rc_passes.c, rc_bind_frame): the
// compute pass's list reads (the gather, shade(), inside_at), one gather each where an SSBO
// load with per-lane addresses loops over the lanes, per component. The same words, so the
// same terms in the same order (docs/raycast-poster.md, "Tenth round"). The host refuses a
// frame whose lists hold more entries than a buffer texture (raycast.c, frame_cast).
#if RC_NODE_TEX
layout(binding = 7) uniform usamplerBuffer u_index_tex;
layout(binding = 8) uniform usamplerBuffer u_index4_tex;
#define LIST_AT(i) texelFetch(u_index_tex, int(i)).x
#define LIST4_AT(q) texelFetch(u_index4_tex, int(q))
#else
#define LIST_AT(i) indices[i]
#define LIST4_AT(q) indices4[q]
#endif

uniform float u_threshold;
uniform float u_inv_tscale;    // gl_FragDepth = t / tscale (linear depth)
uniform int u_shading;
uniform vec2 u_attr_range;
uniform uvec2 u_brute_range;   // RC_BRUTE: the identity list over all nodes
uniform vec3 u_bmin, u_bmax;   // RC_BRUTE: scene bounds
uniform float u_rmin;          // RC_BRUTE: shortest support radius (semi-axis)
uniform vec3 u_amb_lo, u_amb_inv; // ambient grid: texture coordinate = (x - lo) * inv
uniform vec3 u_amb_res;           // voxels per axis
uniform int u_early_out;
uniform int u_eye_outside;     // field(eye) < T, decided on the CPU in double

// Compacted terms of this ray in term_pack's units: (c, sqrt(s) alpha, sqrt(s) / R^2, the
// peak q*), one vec4 so that one dynamic index fetches a term.
vec4 terms[RC_MAXT + 1]; // + 1: the gather's spare slot (rc_gather.glsl, gather_put)
int nterm;
bool overflow;
int n_over; // terms_gather: the kept terms that did not fit (counted once overflowed)
// The node of each compacted term, in two banks of RC_MAXT + 1: terms_gather writes the bank at
// term_bank; terms_keep() freezes that bank for shade() (kept_base, kept_n) and points the
// next gathers at the other, so a walk that solves more segments after its hit keeps the
// hit's nodes without copying them. kept_n < 0: shade() sums over the whole list.
uint term_node[2 * RC_MAXT + 2];
int term_bank, kept_base, kept_n;
uint list_off, list_cnt;
vec3 ray_o, ray_d; // ray_o is the point at t_ref
float T;

// A term as the passes read it: its quadratic in the units of its own strength. With
// rs = sqrt(s), Q = rs q = rs alpha - rs ir2 (u - c)^2 and K = s q^2 = Q^2, so the term
// (c, rs alpha, rs ir2) with strength 1 is the same kernel, and no pass reads s (term_get
// gives 1). The peak of the bounded field's g'' share (taylor_pass), q* = (96 alpha +
// sqrt(9216 alpha^2 + 8064 T / s)) / 336, is rs q* in these units: (96 a + sqrt(9216 a^2 +
// 8064 T)) / 336 with a = rs alpha, computed here once per kept term instead of once per
// term and pass (docs/raycast.md, "Each term's quadratic, once"). terms_gather and
// term_geometry both come here, so a term from the arrays and one from the list are the
// same floats.
vec4 term_pack(float c, float alpha, float ir2, float s)
{
    float rs = sqrt(s);
    float a = rs * alpha;
#if RC_CLASSIC
    float qs = 0.0;
#else
    float qs = (96.0 * a + sqrt(9216.0 * a * a + 8064.0 * T)) / 336.0;
#endif
    return vec4(c, a, rs * ir2, qs);
}

vec4 term_geometry(uint j)
{
    vec4 pr = nodes[j].pr;
#if RC_ANISO
    // the same quadratic from G: alpha = 1 - umin, ir2 = |G d|^2 (field.glsl, fs_aniso_ray);
    // the strength is g1.w, the same float as sa.x, where terms_gather reads it too
    float c, umin, ia;
    vec4 g1 = NODE_G1(j);
    fs_aniso_ray(NODE_G0(j), g1, pr.xyz - ray_o, ray_d, c, umin, ia);
    return term_pack(c, 1.0 - umin, ia, g1.w);
#else
    vec3 op = pr.xyz - ray_o;
    float c = dot(op, ray_d);
    vec3 perp = op - c * ray_d;
    float ir2 = 1.0 / (pr.w * pr.w);
    return term_pack(c, 1.0 - dot(perp, perp) * ir2, ir2, nodes[j].sa.x);
#endif
}

// Term k of the ray in term_pack's units (s = 1), from the compacted arrays or (when they
// overflowed) straight from the list; alpha <= 0 means the ray misses that support; qs is
// the peak of the bounded g'' share.
void term_get(int k, out float c, out float alpha, out float ir2, out float s, out float qs)
{
#if !RC_SPLIT
    vec4 t = terms[k]; // no overflow (RC_SPLIT 0): always the compacted arrays
#else
    vec4 t;
    if (!overflow)
        t = terms[k];
    else
        t = term_geometry(indices[list_off + uint(k)]);
#endif
    c = t.x;
    alpha = t.y;
    ir2 = t.z;
    s = 1.0;
    qs = t.w;
}

// shade() sums over the whole list (the state before any terms_keep).
void terms_forget()
{
    term_bank = 0;
    kept_base = 0;
    kept_n = -1;
}

// The segment just solved holds the hit that shade() will be given: keep its terms' nodes.
// Every term whose support holds the hit point x = ray_o + u ray_d (u in the segment) has
// q > 0 at u on the ray, so terms_gather kept it; the kept nodes are in the list's order,
// so shade() adds the same nonzero terms in the same order as over the whole list.
// Overflowed arrays, and the ambient grid alone (nothing gathered), keep the whole list.
void terms_keep()
{
#if RC_AMBIENT == 1
    kept_n = -1;
#else
    kept_base = term_bank;
    kept_n = overflow ? -1 : nterm;
    term_bank = RC_MAXT + 1 - term_bank;
#endif
}

#if RC_AMBIENT != 0
vec2 ambient_at(float u)
{
    vec3 x = ray_o + u * ray_d;
    return texture(u_ambient, (x - u_amb_lo) * u_amb_inv).rg; // (sum K, sum K^2)
}
#endif

// The loops over the kept terms of sums, g_upper, g_lower and g_leaf: CALL(k) for k in
// [0, nterm), in order. The brute-force pass writes four calls to an iteration (the same
// terms in the same order, so the same floats): llvmpipe caps the loop iterations of an
// invocation group (rc_segment.glsl, loop_cap_reached), and that pass's searches at the
// shortest semi-axis's scale run thousands of passes over the terms.
#if RC_BRUTE
#define TERMS_EACH(CALL)                                                                   \
    for (int k4 = 0; k4 < nterm; k4 += 4) {                                                \
        CALL(k4);                                                                          \
        if (k4 + 1 < nterm)                                                                \
            CALL(k4 + 1);                                                                  \
        if (k4 + 2 < nterm)                                                                \
            CALL(k4 + 2);                                                                  \
        if (k4 + 3 < nterm)                                                                \
            CALL(k4 + 3);                                                                  \
    }
#else
#define TERMS_EACH(CALL)                                                                   \
    for (int k = 0; k < nterm; k++)                                                        \
        CALL(k);
#endif

// One term of sums's loop (TERMS_EACH).
void sums_term(int k, float u, inout float B, inout float A, inout float dB, inout float dA)
{
    float c, alpha, ir2, s, qs;
    term_get(k, c, alpha, ir2, s, qs);
    float w = u - c;
    float q = alpha - w * w * ir2;
    if (q > 0.0) {
        float K = fs_kernel_q(q, s);
        float dK = fs_kernel_dt(q, w, ir2, s);
        B += K;
        A += K * K;
        dB += dK;
        dA += 2.0 * K * dK;
    }
}

// Sums along the ray at u: B = sum K, A = sum K^2, and their u-derivatives.
void sums(float u, out float B, out float A, out float dB, out float dA)
{
    B = 0.0;
    A = 0.0;
    dB = 0.0;
    dA = 0.0;
#if RC_AMBIENT != 1
    #define SUMS_TERM(k) sums_term(k, u, B, A, dB, dA)
    TERMS_EACH(SUMS_TERM)
    #undef SUMS_TERM
#endif
#if RC_AMBIENT == 1
    // Ambient only: the grid's totals, differentiated along the ray by a central difference
    // of the trilinear interpolant.
    float h = 0.01 / max(u_amb_inv.x, max(u_amb_inv.y, u_amb_inv.z));
    vec2 a0 = ambient_at(u), ap = ambient_at(u + h), am = ambient_at(u - h);
    vec2 da = (ap - am) / (2.0 * h);
    B = a0.x;
    A = a0.y;
    dB = da.x;
    dA = da.y;
#elif RC_AMBIENT == 2
    // k nearest exact plus the ambient grid for the rest, without counting the near nodes
    // twice: the grid holds every node's samples at the voxel centres, so grid(x) minus the
    // trilinear interpolant of the k near nodes' own samples at the same 8 centres is the
    // interpolant of the far nodes alone (exactly 0 where the k nodes are all that reach
    // x). Total = exact near sum + that far part. The far part is slowly varying: Newton
    // uses the near derivative only.
    vec3 x = ray_o + u * ray_d;
    vec3 vox = (x - u_amb_lo) * u_amb_inv * u_amb_res - 0.5;
    vec3 i0 = floor(vox), fr = vox - i0;
    vec3 vh = 1.0 / (u_amb_inv * u_amb_res); // voxel size
    vec2 near_i = vec2(0.0);
    for (int cidx = 0; cidx < 8; cidx++) {
        vec3 o = vec3(float(cidx & 1), float((cidx >> 1) & 1), float((cidx >> 2) & 1));
        vec3 wv = mix(1.0 - fr, fr, o);
        float wgt = wv.x * wv.y * wv.z;
        vec3 pc = u_amb_lo + (i0 + o + 0.5) * vh;
        for (uint k = 0u; k < list_cnt; k++) {
            uint j = indices[list_off + k];
            vec4 pr = nodes[j].pr;
            vec3 r = pc - pr.xyz;
#if RC_ANISO
            // the kernel the grid holds (rc_ambient.c): K(|G r|)
            vec3 gr = fs_aniso_apply(NODE_G0(j), NODE_G1(j), r);
            float q = 1.0 - dot(gr, gr);
#else
            float q = 1.0 - dot(r, r) / (pr.w * pr.w);
#endif
            if (q > 0.0) {
                float K = fs_kernel_q(q, nodes[indices[list_off + k]].sa.x);
                near_i += wgt * vec2(K, K * K);
            }
        }
    }
    vec2 far = max(ambient_at(u) - near_i, vec2(0.0));
    B += far.x;
    A += far.y;
#endif
}

// g has the sign of field - T: bounded: A - T B (= B (S^ - T), B > 0 inside any ball);
// classic: B - T.
float g_at(float u, out float dg)
{
    float B, A, dB, dA;
    sums(u, B, A, dB, dA);
#if RC_CLASSIC
    dg = dB;
    return B - T;
#else
    if (B <= 0.0) { // no term: S^ = 0, outside (A - T B would read 0 = "on the surface")
        dg = 0.0;
        return -T;
    }
    dg = dA - T * dB;
    return A - T * B;
#endif
}

// The field minus T and its derivative (Newton works on this, as in the poster).
float f_at(float u, out float df)
{
    float B, A, dB, dA;
    sums(u, B, A, dB, dA);
    df = fs_slope(RC_CLASSIC != 0, A, B, dA, dB);
    return fs_value(RC_CLASSIC != 0, A, B) - T;
}

// The range [kmin, kmax] of term k's kernel K over [ua, ub]: q is a concave parabola in u,
// largest at the clamped vertex, smallest at the farther end (g_upper, g_lower).
void term_k_range(int k, float ua, float ub, out float kmin, out float kmax)
{
    float c, alpha, ir2, s, qs;
    term_get(k, c, alpha, ir2, s, qs);
    float wn = clamp(c, ua, ub) - c;
    float wf = max(abs(ua - c), abs(ub - c));
    float qmax = max(alpha - wn * wn * ir2, 0.0);
    float qmin = max(alpha - wf * wf * ir2, 0.0);
    kmax = fs_kernel_q(qmax, s);
    kmin = fs_kernel_q(qmin, s);
}

// One term of g_upper's loop (TERMS_EACH).
void upper_term(int k, float ua, float ub, inout float sum, inout bool any)
{
    float kmin, kmax;
    term_k_range(k, ua, ub, kmin, kmax);
#if RC_CLASSIC
    sum += kmax;
#else
    sum += max(fs_excess_term(false, kmax, T), fs_excess_term(false, kmin, T));
    any = any || kmax > 0.0;
#endif
}

// An upper bound of g over [ua, ub]: per term, K ranges over [Kmin, Kmax] (q is a concave
// parabola in u: largest at the clamped vertex, smallest at the farther end), and
// h(K) = K^2 - T K is convex, so its maximum over that range is at an end.
float g_upper(float ua, float ub)
{
    float sum = 0.0;
    bool any = false;
    #define UPPER_TERM(k) upper_term(k, ua, ub, sum, any)
    TERMS_EACH(UPPER_TERM)
    #undef UPPER_TERM
#if RC_CLASSIC
    return sum - T;
#else
    return any ? sum : -T; // no term reaches the piece: B = 0 there, outside
#endif
}

int iters_used;
#if RC_REVERSE
// Where the caller expects the next search's crossing (u from the segment's start; outside
// (u0 + 0.02 R, len): no guess): solve_safe's first window then ends a leaf's width before it
// and the next is the two leaves around it. Speed only: every window is searched as any other
// (a window is proven free of crossings or halved), so a wrong guess costs steps, never the
// crossing. The coarse exit's refined pixels guess the samples beside them (rc_exit_coarse.glsl).
float solve_guess = -1.0;
#endif
// Set by a search that returns -1: whether it ended inside (g >= 0 at the segment's end: it
// started inside and never left). solve_split's next piece reads it.
bool end_inside;

// Safeguarded Newton on g in a bracket [a, b] with g(a) < 0 <= g(b).
float refine(float a, float b, float tol, float guess)
{
    float x = guess > a && guess < b ? guess : 0.5 * (a + b);
    for (int i = 0; i < 40; i++) {
        iters_used++;
        float dg;
        float g = g_at(x, dg);
        if (g < 0.0)
            a = x;
        else
            b = x;
        if (b - a <= tol)
            break;
        float xn = x - g / dg;
        if (!(xn > a && xn < b)) {
            xn = 0.5 * (a + b); // Newton left the bracket (or dg = 0): bisect
        } else if (abs(xn - x) <= 0.5 * tol) {
            return xn; // converged inside the bracket
        }
        x = xn;
    }
    return 0.5 * (a + b);
}

// One term of g_lower's loop (TERMS_EACH).
void lower_term(int k, float ua, float ub, inout float sum)
{
    float kmin, kmax;
    term_k_range(k, ua, ub, kmin, kmax);
#if RC_CLASSIC
    sum += kmin;
#else
    float kk = clamp(0.5 * T, kmin, kmax);
    sum += fs_excess_term(false, kk, T);
#endif
}

// A lower bound of g over [ua, ub]: h is convex, its minimum over [Kmin, Kmax] is at the
// clamped K = T/2.
float g_lower(float ua, float ub)
{
    float sum = 0.0;
    #define LOWER_TERM(k) lower_term(k, ua, ub, sum)
    TERMS_EACH(LOWER_TERM)
    #undef LOWER_TERM
#if RC_CLASSIC
    return sum - T;
#else
    return sum;
#endif
}

// One term of g_leaf's loop (TERMS_EACH).
void leaf_term(int k, float ua, float ub, inout float B, inout float A, inout vec2 d)
{
    float c, alpha, ir2, s, qs;
    term_get(k, c, alpha, ir2, s, qs);
    float wa = ua - c, wb = ub - c;
    float wn = clamp(c, ua, ub) - c;
    float wf = max(abs(wa), abs(wb));
    float qmax = max(alpha - wn * wn * ir2, 0.0);
    float qmin = max(alpha - wf * wf * ir2, 0.0);
    float qb = max(alpha - wb * wb * ir2, 0.0);
    float K = fs_kernel_q(qb, s);
    B += K;
    A += K * K;
    // q w over [qmin, qmax] x [wa, wb], q >= 0; K' = f q w with f < 0
    float f = -4.0 * s * ir2;
    float dmin = f * (wb > 0.0 ? qmax * wb : qmin * wb);
    float dmax = f * (wa < 0.0 ? qmax * wa : qmin * wa);
#if RC_CLASSIC
    d += vec2(dmin, dmax);
#else
    float h0 = 2.0 * s * qmin * qmin - T, h1 = 2.0 * s * qmax * qmax - T;
    vec4 pr = vec4(h0 * dmin, h0 * dmax, h1 * dmin, h1 * dmax);
    d += vec2(min(min(pr.x, pr.y), min(pr.z, pr.w)), max(max(pr.x, pr.y), max(pr.z, pr.w)));
#endif
}

// The leaf pass: g at ub (as g_at) and, in the same walk over the terms, bounds of g' over
// [ua, ub] by interval products: per term K' = -4 s q w / R^2 with q in [qmin, qmax] (>= 0)
// and w = u - c in [ua - c, ub - c]; bounded field: g' = sum (2K - T) K'. Returns g(ub);
// gc is g(ub) continuous across support ends (bounded: A - T B, 0 where no term reaches,
// where g reads -T), d = (min, max) of g'.
float g_leaf(float ua, float ub, out float gc, out vec2 d)
{
    float B = 0.0, A = 0.0;
    d = vec2(0.0);
    #define LEAF_TERM(k) leaf_term(k, ua, ub, B, A, d)
    TERMS_EACH(LEAF_TERM)
    #undef LEAF_TERM
#if RC_CLASSIC
    gc = B - T;
    return gc;
#else
    gc = A - T * B;
    return B > 0.0 ? gc : -T;
#endif
}

// The piece search of solve_bisect (below) from the state (a, w, leaving): u >= 0 a root, -1
// none (or the budget spent).
float search_pieces(float len, float R, float a, float w, bool leaving, bool at_guess,
                    float u_p)
{
    float w_leaf = 0.02 * R, w_min = 2e-5 * R, tol = 1e-6 * R;
#if RC_BRUTE
    // A segment through the whole scene at the thinnest support's scale (u_rmin): each
    // support it crosses can cost the halvings from the doubled stretch before it down to
    // a leaf and on to w_min, at its entry and at its exit (log2 of scene / w_min is about
    // 23 for a scene of 10 R and kernels of kappa 16: twice that is under 64 per term).
    int budget = 400 + 64 * nterm;
#else
    int budget = 400;
#endif
    // As solve_safe's loop: only breaks, refine() after the loop, not once per step under
    // an empty lane mask (docs/raycast-poster.md, "Tenth round").
    float res = -3.0, rb = 0.0; // rb: the bracket's end
    bool done = false, bracket = false;
    for (int step = 0; step < budget; step++) {
        iters_used++;
        if (a >= len) {
            end_inside = leaving;
            done = true; // res -1: none
            res = -1.0;
            break;
        }
        w = min(w, len - a);
        float b = a + w;
        // The predicted leaf most likely holds the root: its bound would not prove it, so go
        // straight to the sign test (same logic as an unproven leaf).
        bool proven = at_guess ? false : (leaving ? g_lower(a, b) > 0.0 : g_upper(a, b) < 0.0);
        at_guess = false;
        if (proven) {
            a = b;
            w *= 2.0;
            continue;
        }
        if (w <= w_leaf) {
            float gc;
            vec2 d;
            float gb = g_leaf(a, b, gc, d);
            if (leaving && gb < 0.0) {
                leaving = false; // left the surface inside [a, b]; search on from b
                a = b;
                continue;
            }
            if (!leaving && gb >= 0.0) {
                bracket = true; // the crossing in [a, b]
                rb = b;
                break;
            }
            // No sign change at the end: the piece is one-signed if the line from g(b) with
            // the steepest slope g' allows stays on the side of g(b): g(x) <= g(b) + max(-g'min,
            // 0) (b - x) outside, g(x) >= g(b) - max(g'max, 0) (b - x) while leaving. Near a
            // root, or where g stays a hair from 0, g_upper / g_lower prove nothing even at
            // w_min, and this proves pieces of a width set by g'' instead of |g|.
            bool mono = leaving ? gc - max(d.y, 0.0) * w > 0.0 : gc + max(-d.x, 0.0) * w < 0.0;
            if (mono) {
                a = b;
                w *= 2.0;
                continue;
            }
            if (w <= w_min) {
                a = b; // a tangency thinner than w_min: stepped over
                continue;
            }
        }
        w *= 0.5;
    }
    if (bracket)
        return refine(a, rb, tol, u_p);
    if (!done)
        atomicAdd(counters[8], 1u); // budget exhausted (res -3, counted as a miss; the
                                    // segment is not proven root-free)
    return res;
}

// The hit of this segment: its first crossing of g from < 0 to >= 0 (render/core/cpuref.h's
// definition). A segment that starts inside (g(0) >= 0: the eye is inside the fluid, or the
// ray entered the surface in another ball before this one) first has to leave it; such a
// fragment can only report a crossing at or after the ray's true first crossing, which
// another ball's fragment reports, so the depth test still keeps the exact hit. After
// leaving, the same search goes on over the rest of the segment for the upward crossing.
//
// Search, left to right, relative to t_ref: invariant "no crossing in [0, a], and g < 0 at
// a" (or, while leaving, "g >= 0 on [0, a]"). A piece [a, a + w] is skipped when an
// interval bound proves g < 0 (g >= 0 while leaving) on all of it, then w doubles; otherwise
// it is halved down to w_leaf, where a sign change at its end brackets the crossing to
// within that piece and Newton-bisection refines it to tol. A leaf without a sign change is
// skipped if g(b) and a bound on g' over it prove it one-signed (search_pieces), else halved
// further, so an exit and re-entry inside one leaf is resolved as the halving's samples see
// the exit; a piece of width w_min that is neither proven nor shows a sign change is a
// tangency thinner than w_min: stepped over.
float solve_bisect(float u0, float len, float R, bool clipped, int inner)
{
    float dg;
    end_inside = false;
    // The state at the start: a ball's entry point is often on the surface itself (a lone
    // node's iso-ball is its surface), so look just before it too: outside there and inside
    // at the entry is a crossing at the entry. Points within 1e-5 R outside the ball see the
    // same list up to terms of order 1e-10.
    float g0 = g_at(u0, dg);
    // A piece of solve_split whose predecessor ended outside: g >= 0 at its start is the
    // crossing (the same float g on both sides of the boundary).
    if (g0 >= 0.0 && inner == 1)
        return u0;
    // A segment cut at the clip box's entry (rc_ray.glsl) that starts inside: the surface
    // drawn is the field's inside the box, so its hit is the wall itself, at the entry. No
    // look before it: outside the box nothing is drawn.
    if (g0 >= 0.0 && inner == 0 && seg_wall)
        return u0;
    if (g0 >= 0.0 && !clipped && inner == 0 && g_at(u0 - 1e-5 * R, dg) < 0.0)
        return u0;
    // With the eye outside the surface, a segment that starts inside has a crossing before
    // its start, in another ball: nothing here can win. Its start is an upper bound of the
    // pixel's hit, which the early-out may keep (main).
    if (g0 >= 0.0 && u_eye_outside != 0 && inner == 0)
        return -2.0;
    bool leaving = g0 >= 0.0;
    float w_leaf = 0.02 * R;
    float a = u0, w = len - u0, u_p = -1.0;
    bool at_guess = false; // [a, a + w] is the leaf the predictor points into
    if (!leaving) {
        // Predictor (trusted for nothing but speed): two Newton steps from the entry. If
        // [0, u_p - w_leaf / 2] is proven root-free the search starts just before u_p,
        // skipping the halvings from the whole segment down to a leaf.
        u_p = u0;
        for (int i = 0; i < 2; i++) {
            float df;
            float f = f_at(u_p, df);
            iters_used++;
            u_p = df > 0.0 ? u_p - f / df : len;
        }
        float m = u_p - 0.5 * w_leaf;
        if (m > u0 && m < len) {
            iters_used++;
            if (g_upper(u0, m) < 0.0) {
                a = m;
                w = w_leaf;
                at_guess = true;
            } else {
                w = 0.5 * (m - u0); // the bound is loose near the root: start below it
            }
        }
    }
    return search_pieces(len, R, a, w, leaving, at_guess, u_p);
}
