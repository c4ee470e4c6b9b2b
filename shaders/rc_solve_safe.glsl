// rc_solve_safe.glsl: the safe solver (RC_SOLVER 1), moved out of rc_solve.glsl and
// included right after it by the same passes (rc_cast.frag, rc_pixel.comp): solve_safe, the
// second-order search of docs/raycast.md, "The safe solver", with its pass over the terms
// (taylor_pass) and what each point proves (taylor_reach, taylor_point). It builds on
// rc_solve.glsl's terms, bounds and solve_bisect; rc_segment.glsl calls it.
// Adds one term's K, K^2, dK/du and d(K^2)/du at w = u - c (q = alpha - w^2 / R^2) to
// acc = (B, A, dB, dA); nothing outside its support.
void term_sums_add(float q, float w, float ir2, float s, inout vec4 acc)
{
    if (q > 0.0) {
        float K = fs_kernel_q(q, s), dK = fs_kernel_dt(q, w, ir2, s);
        acc += vec4(K, K * K, dK, 2.0 * K * dK);
    }
}

// The bounded field's g'' share of one term at q (below), with ss = s^2, ts = T s.
float term_g2_bounded(float q, float alpha, float ir2, float ss, float ts)
{
    return ir2 * (ss * q * q * (48.0 * alpha - 56.0 * q) - ts * (8.0 * alpha - 12.0 * q));
}

// One pass over the terms for solve_safe: g and g' at two points p and x, and bounds
// [mlo, mhi] of g'' over [lo, hi] (which holds both). Per term along the ray, with
// q = alpha - (u - c)^2 / R^2 in [qmin, qmax] over [lo, hi]:
//   classic  K''           = s / R^2 (8 alpha - 12 q): linear, its range from the ends;
//   bounded  (K^2 - T K)'' = (s^2 (48 alpha q^2 - 56 q^3) - T s (8 alpha - 12 q)) / R^2: a
//            cubic that rises up to its one maximum at q* > 0 and falls after it, so its
//            range is the smaller end up to the value at q* clamped into [qmin, qmax]
//            (s > 0: nodeset.c validates it).
// Outside its support a term and its g'' are 0, and g is C^1 across the support's end (the
// term's value and slope vanish there), so where the window leaves a support its range
// takes 0 in. The values are A - T B, continuous (0 where no term reaches: only the
// brute-force pass has such points, and it does not come here; a ball's own term covers
// its segment).
void taylor_pass(float p, float x, float lo, float hi, out float gp, out float dp,
                 out float gx, out float dx, out float mlo, out float mhi)
{
    vec4 sp = vec4(0.0), sx = vec4(0.0); // (B, A, dB, dA) at p and at x
    mlo = 0.0;
    mhi = 0.0;
    for (int k = 0; k < nterm; k++) {
        float c, alpha, ir2, s, qs;
        term_get(k, c, alpha, ir2, s, qs);
        float wp = p - c, wx = x - c;
        term_sums_add(alpha - wp * wp * ir2, wp, ir2, s, sp);
        term_sums_add(alpha - wx * wx * ir2, wx, ir2, s, sx);
        float wn = clamp(c, lo, hi) - c;
        float wf = max(abs(lo - c), abs(hi - c));
        float q1 = alpha - wn * wn * ir2, qmin = alpha - wf * wf * ir2;
        if (q1 > 0.0) {
            float q0 = max(qmin, 0.0);
#if RC_CLASSIC
            float lo_t = s * ir2 * (8.0 * alpha - 12.0 * q1);
            float hi_t = s * ir2 * (8.0 * alpha - 12.0 * q0);
#else
            float ss = s * s, ts = T * s;
            float lo_t = min(term_g2_bounded(q0, alpha, ir2, ss, ts),
                             term_g2_bounded(q1, alpha, ir2, ss, ts));
            float hi_t = term_g2_bounded(clamp(qs, q0, q1), alpha, ir2, ss, ts);
#endif
            bool out_part = !(qmin > 0.0);
            mlo += out_part ? min(lo_t, 0.0) : lo_t;
            mhi += out_part ? max(hi_t, 0.0) : hi_t;
        }
    }
#if RC_CLASSIC
    gp = sp.x - T;
    dp = sp.z;
    gx = sx.x - T;
    dx = sx.z;
#else
    gp = sp.y - T * sp.x;
    dp = sp.w - T * sp.z;
    gx = sx.y - T * sx.x;
    dx = sx.w - T * sx.z;
#endif
}

// How far g stays proven < 0 from a point where it is g0 < 0 with slope g1 and g'' <= m:
// the first h > 0 where g0 + g1 h + m h^2 / 2 reaches 0 (1e30: never), in the form that
// does not cancel. 0 unless g0 < 0. (With the signs turned, the same gives how far g stays
// >= 0 backwards from a point where g > 0: taylor_reach(-g, g', -mlo).)
float taylor_reach(float g0, float g1, float m)
{
    if (!(g0 < 0.0))
        return 0.0;
    float disc = g1 * g1 - 2.0 * m * g0;
    if (disc < 0.0)
        return 1e30;
    float den = g1 + sqrt(disc);
    return den > 0.0 ? -2.0 * g0 / den : 1e30;
}

// What one evaluated point p (g = gp, g' = dp) in the window [a, b] proves, with g'' in
// [mlo, mhi] there. Invariant kept: no crossing in [0, a), and, once bracketed, g(b) >= 0.
// A point with g >= 0 at or after a bounds the first crossing: b moves to it (with g' > 0
// on the window, mono, further: g stays >= 0 back to where the lower Taylor bound reaches
// 0). A point with g < 0 moves a past it (as far as the upper Taylor bound stays < 0) when
// [a, p] is proven too: p is a, or the bound backwards from p reaches a, or mono.
void taylor_point(float p, float gp, float dp, float mlo, float mhi, bool mono, float lo,
                  float hi, inout float a, inout float b, inout bool bracket)
{
    if (gp >= 0.0) {
        if (p >= a) {
            b = min(b, mono ? max(p - taylor_reach(-gp, dp, -mlo), a) : p);
            bracket = true;
            // with g' > 0, g < 0 before where the upper bound backwards reaches 0
            float h = taylor_reach(-gp, dp, -mhi);
            if (mono && p - h >= lo)
                a = max(a, min(p - h, b));
        }
    } else {
        if (p <= a || mono || a > p - taylor_reach(gp, -dp, mhi))
            a = max(a, min(p + taylor_reach(gp, dp, mhi), min(hi, b)));
        // g >= 0 where the lower bound forwards reaches 0: a crossing at or before it
        float h = taylor_reach(gp, dp, mlo);
        if (p + h <= hi && p + h >= a) {
            b = min(b, p + h);
            bracket = true;
        }
    }
}

// The hit of this segment (the first crossing of g from < 0 to >= 0, as solve_bisect) by a
// second-order search: docs/raycast.md, "The safe solver". Each step is one pass over the
// terms (taylor_pass, two points and the bounds of g'' over the window [a, b]) and moves
// a and b by what the points prove (taylor_point). Searching (no g >= 0 seen yet), the
// points are a and the window's end b: a window they prove is skipped and the next is
// twice as wide, one they do not is halved from the start they proved; a point with
// g >= 0 opens the bracket. Bracketed, while the bounds prove g' > 0 on [a, b] (one
// crossing, so every sign is decisive) the two points straddle the Newton estimate by its
// error bound; otherwise they are a and Newton from b (the bisection point when that
// leaves the bracket). Done when b - a <= tol. A window narrower than w_min that neither
// proves nor shows a sign change is a tangency thinner than w_min: stepped over, as in
// solve_bisect. Segments that start inside, and the brute-force pass (whose segments cross
// gaps with no term), go to solve_bisect.
float solve_safe(float u0, float len, float R, bool clipped, int inner)
{
    end_inside = false;
#if RC_BRUTE
    return solve_bisect(u0, len, R, clipped, inner);
#else
    float tol = 1e-6 * R, w_min = 2e-5 * R;
    // The first window is the segment's first quarter: on the simulator's frames 92 % of
    // the hits lie in the first 40 % of their segment (the ray meets the surface soon after
    // it enters the ball's iso-ellipsoid), and a narrower window bounds g'' tighter. Speed
    // only: a window the points prove is followed by one twice as wide, as before.
    float a = u0, b = u0 + 0.25 * (len - u0), p = u0, x = b, hi = b;
#if RC_REVERSE
    float gw = 0.02 * R; // a leaf (w_leaf of solve_bisect)
    bool guided = solve_guess - gw > u0 && solve_guess < len;
    if (guided) {
        b = solve_guess - gw; // the first window: up to a leaf before the guess
        x = b;
        hi = b;
    }
#endif
    bool bracket = false;
    // The loop only breaks; the results and solve_bisect come after it. llvmpipe runs the
    // body of an if under a lane mask whether or not any lane takes it, so a call in the
    // loop (solve_bisect's code, its own loops) ran once more on every step, and each
    // return in the loop became a mask too (docs/raycast-poster.md, "Tenth round").
    float res = -3.0;
    bool done = false, bisect = false;
    for (int step = 0; step < 100; step++) {
        iters_used++;
        float lo = a;
        float gp, dp, gx, dx, mlo, mhi;
        taylor_pass(p, x, lo, hi, gp, dp, gx, dx, mlo, mhi);
        if (step == 0 && !(gp < 0.0)) {
            bisect = true; // starts inside or on the surface
            break;
        }
        // g' > 0 on [lo, hi]: from each point, g'' >= mlo ahead and <= mhi behind
        float dmin_p = min(dp + min(mlo, 0.0) * (hi - p), dp - max(mhi, 0.0) * (p - lo));
        float dmin_x = min(dx + min(mlo, 0.0) * (hi - x), dx - max(mhi, 0.0) * (x - lo));
        float dmin = max(dmin_p, dmin_x);
        bool mono = dmin > 0.0;
        taylor_point(p, gp, dp, mlo, mhi, mono, lo, hi, a, b, bracket);
        taylor_point(x, gx, dx, mlo, mhi, mono, lo, hi, a, b, bracket);
        if (!bracket) {
            float w;
            if (a >= b) {
                w = 2.0 * (b - lo); // the window is proven: on to the next, twice as wide
#if RC_REVERSE
                if (guided && step == 0)
                    w = 2.0 * gw; // proven up to the guess: next the leaves around it
#endif
            } else {
                w = 0.5 * (b - a);
                if (w < w_min) {
                    w = 2.0 * w_min; // a tangency thinner than w_min: stepped over
                    a = b;
                }
            }
            if (a >= len) {
                done = true; // res -1: no crossing
                res = -1.0;
                break;
            }
            b = min(a + w, len);
            p = a;
            x = b;
            hi = b;
            continue;
        }
        if (b - a <= tol) {
            done = true;
            res = 0.5 * (a + b);
            break;
        }
        // the next points
        bool use_x = abs(gx * dp) < abs(gp * dx); // the point nearer its root (|g / g'|)
        float gn = use_x ? gx : gp, dn = use_x ? dx : dp, pn = use_x ? x : p;
        if (mono) {
            float sn = gn / dn;
            float err = 0.75 * max(abs(mlo), abs(mhi)) * sn * sn / dmin;
            float est = pn - sn, del = max(0.3 * tol, err);
            est = est > a && est < b ? est : 0.5 * (a + b);
            p = max(est - del, a);
            x = est;
        } else {
            float xn = p - gp / dp; // Newton from the first point (a or left of it)
            p = a;
            x = xn > a && xn < b ? xn : 0.5 * (a + b);
        }
        hi = min(b, x + (x - a)); // the window: g'' bounds are tighter on less
    }
    if (bisect)
        return solve_bisect(u0, len, R, clipped, inner);
    if (!done)
        atomicAdd(counters[8], 1u); // budget exhausted (res -3, counted as a miss; the
                                    // segment is not proven root-free)
    return res;
#endif
}
