/* view_orbit.c: the interactive camera of the viewer window.
 *
 * The camera orbits a target point on a sphere: distance, yaw about the up axis, pitch
 * above the plane perpendicular to it (clamped short of the poles, where yaw is undefined
 * and the view basis would flip). The frame (e1, e2, up) is fixed when the orbit is made
 * from a camera, so a round trip camera -> orbit -> camera gives the same eye back. Panning
 * moves the target in the view plane by the world size of a pixel at the target's depth,
 * so the point under the cursor follows the cursor; zoom scales the distance.
 */
#include "view.h"

#include <math.h>

#define PITCH_MAX 1.55 /* about 88.8 degrees */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    out[0] = t[0], out[1] = t[1], out[2] = t[2];
}

static double normalize3(double v[3])
{
    double n = sqrt(dot3(v, v));
    if (n > 0)
        for (int k = 0; k < 3; k++)
            v[k] /= n;
    return n;
}

void view_orbit_from_camera(view_orbit *o, const core_camera *c)
{
    double d[3];
    for (int k = 0; k < 3; k++) {
        o->at[k] = c->at[k];
        o->up[k] = c->up[k];
        d[k] = c->eye[k] - c->at[k];
    }
    if (normalize3(o->up) == 0)
        o->up[0] = 0, o->up[1] = 1, o->up[2] = 0;
    o->dist = normalize3(d);
    if (!(o->dist > 0)) {
        o->dist = 1;
        d[0] = 0, d[1] = 0, d[2] = 1;
    }
    double h = dot3(d, o->up);
    for (int k = 0; k < 3; k++)
        o->e1[k] = d[k] - h * o->up[k];
    if (normalize3(o->e1) < 1e-9) { /* looking along up: any perpendicular will do */
        double a[3] = {1, 0, 0};
        if (fabs(o->up[0]) > 0.9)
            a[0] = 0, a[1] = 1;
        cross3(o->up, a, o->e1);
        normalize3(o->e1);
    }
    cross3(o->up, o->e1, o->e2);
    o->yaw = 0;
    o->pitch = asin(h > 1 ? 1 : h < -1 ? -1 : h);
    if (o->pitch > PITCH_MAX)
        o->pitch = PITCH_MAX;
    if (o->pitch < -PITCH_MAX)
        o->pitch = -PITCH_MAX;
}

void view_orbit_to_camera(const view_orbit *o, core_camera *c)
{
    double cp = cos(o->pitch), sp = sin(o->pitch), cy = cos(o->yaw), sy = sin(o->yaw);
    for (int k = 0; k < 3; k++) {
        double d = cp * (cy * o->e1[k] + sy * o->e2[k]) + sp * o->up[k];
        c->at[k] = o->at[k];
        c->eye[k] = o->at[k] + o->dist * d;
        c->up[k] = o->up[k];
    }
}

void view_orbit_rotate(view_orbit *o, double dx_px, double dy_px)
{
    const double rad_per_px = 0.01;
    o->yaw -= dx_px * rad_per_px;
    o->pitch += dy_px * rad_per_px;
    if (o->pitch > PITCH_MAX)
        o->pitch = PITCH_MAX;
    if (o->pitch < -PITCH_MAX)
        o->pitch = -PITCH_MAX;
    o->yaw = fmod(o->yaw, 2 * M_PI);
}

void view_orbit_pan(view_orbit *o, double dx_px, double dy_px, const core_camera *c)
{
    double f[3], r[3], u[3];
    core_camera_basis(c, f, r, u);
    int h = c->height > 0 ? c->height : 1;
    double fov = c->fov_deg > 0 ? c->fov_deg : 40;
    double px = 2.0 * o->dist * tan(fov * M_PI / 360.0) / h; /* world size of a pixel */
    for (int k = 0; k < 3; k++)
        o->at[k] += (-dx_px * r[k] + dy_px * u[k]) * px;
}

void view_orbit_zoom(view_orbit *o, double steps)
{
    o->dist *= pow(0.9, steps);
    if (o->dist < 1e-6)
        o->dist = 1e-6;
    if (o->dist > 1e9)
        o->dist = 1e9;
}

void view_camera_clip(core_camera *c, const float lo[3], const float hi[3])
{
    double centre[3], rad = 0, dc = 0;
    for (int k = 0; k < 3; k++) {
        double l = lo[k], h = hi[k];
        if (!(l <= h))
            l = h = 0;
        centre[k] = 0.5 * (l + h);
        rad += 0.25 * (h - l) * (h - l);
        dc += (c->eye[k] - centre[k]) * (c->eye[k] - centre[k]);
    }
    rad = sqrt(rad) * 1.05 + 1e-6;
    dc = sqrt(dc);
    double zn = 0.95 * (dc - rad), zf = dc + rad;
    c->znear = zn > 1e-4 * zf ? zn : 1e-4 * zf;
    c->zfar = zf;
}
