/* rc_cull.c: interior culling: nodes whose whole ball lies inside the surface draw no box.
 *
 * Test. Let g = sum_j h(K_j) with h(K) = K^2 - T K for the bounded field (g = B (S^ - T),
 * so g > 0 <=> S^ > T where B > 0) and g = sum_j K_j - T for the classic one. Only the
 * nodes of i's exact list have support reaching ball i; the others are 0 there. Over a box
 * C covering part of the ball, node j's distance ranges over [dmin, dmax] (nearest point,
 * farthest corner) and K_j over [K(dmax), K(dmin)]; h is convex with its minimum -T^2/4 at
 * K = T/2, so min_C h(K_j) is h at the clamped K = T/2. If the sum of those minima is > 0
 * for each of the 8 octant boxes of the ball's cube, g > 0 on the whole ball: the ball holds
 * no surface point.
 *
 * Why no pixel changes. A pixel's hit is the ray's first crossing t* > 0 of field - T from
 * < 0 to >= 0 (cpuref.h; with the eye inside the fluid, the first re-entry). The point
 * o + t* d is a surface point; the surface lies in the union of the balls and in no culled
 * ball (they hold no surface point), so it lies in a drawn ball j. The ray has no crossing
 * in (0, t*), so t* is the first crossing of j's segment: if that segment starts inside,
 * the ray must leave the surface between the segment's start and t* (t* is a crossing
 * into it), and j's search first leaves, then finds t*; every other fragment reports a
 * crossing >= t*.
 * So the nearest fragment, its depth and its point are those of the unculled image; the
 * normal is evaluated at the same point from an exact list, so it agrees up to the float
 * rounding of a different summation order when two boxes tie.
 */
#include "rc_internal.h"

#include <math.h>

/* Subdivision depth of the ball's cube: 8^3 leaf boxes of side rho/4 at most. */
#define RC_CULL_DEPTH 3

static double kernel(double s, double r2, double R)
{
    double q = 1.0 - r2 / (R * R);
    return q > 0.0 ? s * q * q : 0.0;
}

/* 1 when field > T provably holds on all of the box [lo, hi]. Per term j, K_j ranges over
 * [kmin, kmax] on the box (nearest point, farthest corner). Two sufficient tests, each a
 * sum of per-term bounds: the interval of g (sum of min h(K_j)), and, for the bounded field,
 * A >= sum kmin^2 > T sum kmax >= T B (monotone sums, no cancellation between terms). */
static int box_inside(const rc_node *nodes, const uint32_t *idx, uint32_t cnt, const double lo[3],
                      const double hi[3], double T, rc_field field)
{
    double gsum = field == RC_FIELD_CLASSIC ? -T : 0.0, alo = 0.0, bhi = 0.0;
    for (uint32_t m = 0; m < cnt; m++) {
        const rc_node *b = &nodes[idx[m]];
        const double p[3] = {b->x, b->y, b->z};
        double dmin2 = 0.0, dmax2 = 0.0;
        for (int k = 0; k < 3; k++) {
            double e = p[k] < lo[k] ? lo[k] - p[k] : (p[k] > hi[k] ? p[k] - hi[k] : 0.0);
            double f = fmax(fabs(p[k] - lo[k]), fabs(p[k] - hi[k]));
            dmin2 += e * e;
            dmax2 += f * f;
        }
        double kmax = kernel(b->s, dmin2, b->r), kmin = kernel(b->s, dmax2, b->r);
        if (field == RC_FIELD_CLASSIC) {
            gsum += kmin;
        } else {
            double k = T / 2 < kmin ? kmin : (T / 2 > kmax ? kmax : T / 2);
            gsum += k * (k - T);
            alo += kmin * kmin;
            bhi += kmax;
        }
    }
    return gsum > 0.0 || (field == RC_FIELD_BOUNDED && alo > 0.0 && alo > T * bhi);
}

/* Whether the part of ball (c, rad) inside box [lo, hi] is provably inside: the box itself,
 * or else its 8 octants down to depth levels; boxes that miss the ball need nothing. */
static int ball_part_inside(const rc_node *nodes, const uint32_t *idx, uint32_t cnt,
                            const double c[3], double rad, const double lo[3], const double hi[3],
                            double T, rc_field field, int depth)
{
    double d2 = 0.0;
    for (int k = 0; k < 3; k++) {
        double e = c[k] < lo[k] ? lo[k] - c[k] : (c[k] > hi[k] ? c[k] - hi[k] : 0.0);
        d2 += e * e;
    }
    if (d2 >= rad * rad)
        return 1;
    if (box_inside(nodes, idx, cnt, lo, hi, T, field))
        return 1;
    if (depth == 0)
        return 0;
    for (int o = 0; o < 8; o++) {
        double l[3], h[3];
        for (int k = 0; k < 3; k++) {
            double mid = 0.5 * (lo[k] + hi[k]);
            l[k] = (o >> k) & 1 ? mid : lo[k];
            h[k] = (o >> k) & 1 ? hi[k] : mid;
        }
        if (!ball_part_inside(nodes, idx, cnt, c, rad, l, h, T, field, depth - 1))
            return 0;
    }
    return 1;
}

uint32_t rc_cull_interior(const rc_node *nodes, const float *ball, const rc_lists *exact,
                          float threshold, rc_field field, uint8_t *inside)
{
    uint32_t culled = 0;
    double T = threshold;
    for (uint32_t i = 0; i < exact->nodes; i++) {
        inside[i] = 0;
        const uint32_t *idx = exact->index + exact->range[2 * i];
        uint32_t cnt = exact->range[2 * i + 1];
        const double c[3] = {nodes[i].x, nodes[i].y, nodes[i].z};
        double b = ball[i];
        if (!(b > 0.0))
            continue;
        /* Necessary: the centre itself must be inside (cheap rejection). */
        if (!box_inside(nodes, idx, cnt, c, c, T, field))
            continue;
        const double lo[3] = {c[0] - b, c[1] - b, c[2] - b}, hi[3] = {c[0] + b, c[1] + b, c[2] + b};
        int ok = ball_part_inside(nodes, idx, cnt, c, b, lo, hi, T, field, RC_CULL_DEPTH);
        if (ok) {
            inside[i] = 1;
            culled++;
        }
    }
    return culled;
}
