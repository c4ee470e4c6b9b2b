/* collide.c: particles against the tank walls and static obstacles.
 *
 * A position-level projection after each step: a particle found inside an obstacle is moved
 * to the nearest point of its surface; one past a tank wall is moved onto the wall. The
 * velocity's normal component, if it points into the solid, is reflected and scaled by the
 * restitution e; the tangential component loses friction * (1 + e) |v_n| of its magnitude
 * (Coulomb: the tangential impulse is bounded by mu times the normal impulse), never
 * reversing. The tank goes last and clamps each coordinate, so a finite position always
 * ends inside the closed tank box, whatever the obstacles did. NaN passes through untouched
 * (every comparison is false) and is caught by the blow-up check. */
#include "sph.h"

#include <math.h>

static void bounce(float v[3], const float n[3], float e, float mu)
{
    float vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
    if (!(vn < 0.0f))
        return; /* leaving the surface already */
    float vt[3] = {v[0] - vn * n[0], v[1] - vn * n[1], v[2] - vn * n[2]};
    float vt_len = sqrtf(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
    float keep = 1.0f;
    if (vt_len > 0.0f) {
        keep = 1.0f - mu * (1.0f + e) * (-vn) / vt_len;
        if (keep < 0.0f)
            keep = 0.0f;
    }
    for (int a = 0; a < 3; a++)
        v[a] = keep * vt[a] - e * vn * n[a];
}

int sph_point_in_obstacle(const geom_shape *o, const float x[3])
{
    if (o->kind == GEOM_BOX) {
        for (int a = 0; a < 3; a++)
            if (!(x[a] > o->a[a] && x[a] < o->b[a]))
                return 0;
        return 1;
    }
    float d2 = 0.0f;
    for (int a = 0; a < 3; a++) {
        float d = x[a] - o->a[a];
        d2 += d * d;
    }
    return d2 < o->b[0] * o->b[0];
}

static void collide_box_obstacle(const sph_box *b, float e, float mu, float x[3], float v[3])
{
    /* Inside: leave through the face of least penetration. */
    int best_axis = 0, best_side = 0;
    float best = INFINITY;
    for (int a = 0; a < 3; a++) {
        float dlo = x[a] - b->min[a], dhi = b->max[a] - x[a];
        if (dlo < best) {
            best = dlo;
            best_axis = a;
            best_side = -1;
        }
        if (dhi < best) {
            best = dhi;
            best_axis = a;
            best_side = 1;
        }
    }
    float n[3] = {0, 0, 0};
    n[best_axis] = (float)best_side;
    x[best_axis] = best_side < 0 ? b->min[best_axis] : b->max[best_axis];
    bounce(v, n, e, mu);
}

static void collide_sphere_obstacle(const geom_shape *o, float e, float mu, float x[3], float v[3])
{
    float d[3] = {x[0] - o->a[0], x[1] - o->a[1], x[2] - o->a[2]};
    float len = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    float n[3] = {0, 1, 0}; /* at the exact centre, leave upwards */
    if (len > 0.0f)
        for (int a = 0; a < 3; a++)
            n[a] = d[a] / len;
    for (int a = 0; a < 3; a++)
        x[a] = o->a[a] + o->b[0] * n[a];
    bounce(v, n, e, mu);
}

void sph_collide(const sph_box *tank, const geom_shape *obs, uint32_t nobs, float restitution,
                 float friction, float x[3], float v[3])
{
    for (uint32_t k = 0; k < nobs; k++) {
        if (!sph_point_in_obstacle(&obs[k], x))
            continue;
        if (obs[k].kind == GEOM_BOX) {
            sph_box b = sph_shape_box(&obs[k]);
            collide_box_obstacle(&b, restitution, friction, x, v);
        } else {
            collide_sphere_obstacle(&obs[k], restitution, friction, x, v);
        }
    }
    for (int a = 0; a < 3; a++) {
        float n[3] = {0, 0, 0};
        if (x[a] < tank->min[a]) {
            x[a] = tank->min[a];
            n[a] = 1.0f;
            bounce(v, n, restitution, friction);
        } else if (x[a] > tank->max[a]) {
            x[a] = tank->max[a];
            n[a] = -1.0f;
            bounce(v, n, restitution, friction);
        }
    }
}
