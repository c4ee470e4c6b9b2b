/* camera.c: the pinhole camera every renderer shares (camera.h).
 *
 * One definition of the ray through an image point, and matrices built from the same basis,
 * so that GL rasterisation, the CPU reference and the mesh rasteriser agree pixel for pixel:
 * for image point (px, py) the ray direction is
 *   d = normalize(f + x tan(fov/2) aspect r + y tan(fov/2) u),
 *   x = 2 px / width - 1,  y = 1 - 2 py / height   (row 0 at the top),
 * and proj * view maps eye + t d to NDC (x, y), i.e. back to (px, py). The projection is
 * OpenGL's perspective (gluPerspective) with the camera's znear/zfar along the view axis.
 */
#include "camera.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

static void v_sub(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}

static double v_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void v_cross(const double a[3], const double b[3], double o[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    o[0] = x;
    o[1] = y;
    o[2] = z;
}

static int v_normalize(double v[3])
{
    double l = sqrt(v_dot(v, v));
    if (!(l > 0.0) || !isfinite(l))
        return -1;
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
    return 0;
}

static double cam_aspect(const core_camera *c)
{
    return (c->width > 0 && c->height > 0) ? (double)c->width / (double)c->height : 1.0;
}

static double cam_fov(const core_camera *c)
{
    return (c->fov_deg > 0.0 && c->fov_deg < 180.0) ? c->fov_deg : 40.0;
}

void core_camera_basis(const core_camera *c, double f[3], double r[3], double u[3])
{
    v_sub(c->at, c->eye, f);
    if (v_normalize(f) != 0) {
        f[0] = 0.0;
        f[1] = 0.0;
        f[2] = -1.0;
    }
    double up[3] = {c->up[0], c->up[1], c->up[2]};
    /* An up parallel to the view direction (or zero) has no meaning: pick another axis. */
    double cr[3];
    v_cross(f, up, cr);
    if (v_normalize(up) != 0 || sqrt(v_dot(cr, cr)) < 1e-9 * sqrt(v_dot(up, up))) {
        up[0] = 0.0;
        up[1] = 1.0;
        up[2] = 0.0;
        if (fabs(f[1]) > 0.99) {
            up[1] = 0.0;
            up[2] = 1.0;
        }
    }
    v_cross(f, up, r);
    v_normalize(r);
    v_cross(r, f, u);
    v_normalize(u);
}

void core_camera_ray(const core_camera *c, double px, double py, double o[3], double d[3])
{
    double f[3], r[3], u[3];
    core_camera_basis(c, f, r, u);
    double w = c->width > 0 ? c->width : 1, h = c->height > 0 ? c->height : 1;
    double ty = tan(cam_fov(c) * M_PI / 360.0);
    double tx = ty * cam_aspect(c);
    double x = (2.0 * px / w - 1.0) * tx;
    double y = (1.0 - 2.0 * py / h) * ty;
    for (int k = 0; k < 3; k++) {
        o[k] = c->eye[k];
        d[k] = f[k] + x * r[k] + y * u[k];
    }
    v_normalize(d);
}

void core_camera_matrices(const core_camera *c, float view[16], float proj[16])
{
    double f[3], r[3], u[3];
    core_camera_basis(c, f, r, u);
    /* view: rows r, u, -f; column-major m[col*4 + row] */
    for (int i = 0; i < 16; i++)
        view[i] = proj[i] = 0.0f;
    for (int k = 0; k < 3; k++) {
        view[k * 4 + 0] = (float)r[k];
        view[k * 4 + 1] = (float)u[k];
        view[k * 4 + 2] = (float)-f[k];
    }
    view[12] = (float)-v_dot(r, c->eye);
    view[13] = (float)-v_dot(u, c->eye);
    view[14] = (float)v_dot(f, c->eye);
    view[15] = 1.0f;

    double n = c->znear > 0.0 ? c->znear : 0.01;
    double fa = c->zfar > n ? c->zfar : n * 1000.0;
    double ty = tan(cam_fov(c) * M_PI / 360.0);
    proj[0] = (float)(1.0 / (ty * cam_aspect(c)));
    proj[5] = (float)(1.0 / ty);
    proj[10] = (float)(-(fa + n) / (fa - n));
    proj[11] = -1.0f;
    proj[14] = (float)(-2.0 * fa * n / (fa - n));
}

void core_camera_frame_bounds(core_camera *c, const float lo[3], const float hi[3])
{
    double centre[3], rad = 0.0;
    int empty = 0;
    for (int k = 0; k < 3; k++)
        if (!(lo[k] <= hi[k]) || !isfinite(lo[k]) || !isfinite(hi[k]))
            empty = 1;
    for (int k = 0; k < 3; k++) {
        centre[k] = empty ? 0.0 : 0.5 * ((double)lo[k] + hi[k]);
        double e = empty ? 1.0 : 0.5 * ((double)hi[k] - lo[k]);
        rad += e * e;
    }
    rad = sqrt(rad);
    if (!(rad > 1e-6))
        rad = 1e-6;
    c->fov_deg = cam_fov(c);
    double half_v = c->fov_deg * M_PI / 360.0;
    double half_h = atan(tan(half_v) * cam_aspect(c));
    double half = half_v < half_h ? half_v : half_h;
    /* The bounding sphere fits the narrower fov when dist >= rad / sin(half); 5 % margin. */
    double dist = 1.05 * rad / sin(half);
    double dir[3] = {0.45, 0.35, 1.0}; /* from the centre: to the right, above, in front */
    v_normalize(dir);
    for (int k = 0; k < 3; k++) {
        c->at[k] = centre[k];
        c->eye[k] = centre[k] + dist * dir[k];
    }
    c->up[0] = 0.0;
    c->up[1] = 1.0;
    c->up[2] = 0.0;
    double zn = 0.95 * (dist - rad);
    c->znear = zn > 1e-4 * dist ? zn : 1e-4 * dist;
    c->zfar = dist + 1.05 * rad;
}

int core_parse_vec3(const char *s, double v[3])
{
    if (!s)
        return -EINVAL;
    const char *p = s;
    double t[3];
    for (int k = 0; k < 3; k++) {
        char *e;
        t[k] = strtod(p, &e);
        if (e == p || !isfinite(t[k]))
            return -EINVAL;
        while (*e == ' ')
            e++;
        if (k < 2) {
            if (*e != ',')
                return -EINVAL;
            p = e + 1;
        } else if (*e != '\0') {
            return -EINVAL;
        }
    }
    v[0] = t[0];
    v[1] = t[1];
    v[2] = t[2];
    return 0;
}
