/* test_core_camera: the camera convention (camera.h): rays through pixel centres, an
 * orthonormal basis, matrices that project the look-at point to the image centre and bring
 * eye + t d for pixel (i, j) back to pixel (i, j), the aspect ratio against a projection
 * worked out by hand, and the default framing. */
#include "camera.h"
#include "check.h"

#include <math.h>
#include <string.h>

static void mat_apply(const float m[16], const double p[4], double o[4])
{
    for (int r = 0; r < 4; r++)
        o[r] =
            m[0 * 4 + r] * p[0] + m[1 * 4 + r] * p[1] + m[2 * 4 + r] * p[2] + m[3 * 4 + r] * p[3];
}

/* World point to pixel coordinates via proj * view (NDC y up, row 0 at the top). */
static void project(const core_camera *c, const double x[3], double *px, double *py)
{
    float view[16], proj[16];
    core_camera_matrices(c, view, proj);
    double p[4] = {x[0], x[1], x[2], 1.0}, v[4], q[4];
    mat_apply(view, p, v);
    mat_apply(proj, v, q);
    *px = (q[0] / q[3] + 1.0) * 0.5 * c->width;
    *py = (1.0 - q[1] / q[3]) * 0.5 * c->height;
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void check_camera(const core_camera *c)
{
    double f[3], r[3], u[3];
    core_camera_basis(c, f, r, u);
    CHECK_NEAR(dot(f, f), 1.0, 1e-12);
    CHECK_NEAR(dot(r, r), 1.0, 1e-12);
    CHECK_NEAR(dot(u, u), 1.0, 1e-12);
    CHECK_NEAR(dot(f, r), 0.0, 1e-12);
    CHECK_NEAR(dot(f, u), 0.0, 1e-12);
    CHECK_NEAR(dot(r, u), 0.0, 1e-12);
    /* right-handed: r x u = -f (OpenGL: camera looks down -z) */
    double cx = r[1] * u[2] - r[2] * u[1], cy = r[2] * u[0] - r[0] * u[2],
           cz = r[0] * u[1] - r[1] * u[0];
    CHECK_NEAR(cx, -f[0], 1e-12);
    CHECK_NEAR(cy, -f[1], 1e-12);
    CHECK_NEAR(cz, -f[2], 1e-12);

    double px, py;
    project(c, c->at, &px, &py);
    CHECK_NEAR(px, 0.5 * c->width, 1e-3);
    CHECK_NEAR(py, 0.5 * c->height, 1e-3);

    /* the centre ray (image centre) is the forward axis */
    double o[3], d[3];
    core_camera_ray(c, 0.5 * c->width, 0.5 * c->height, o, d);
    CHECK_NEAR(dot(d, f), 1.0, 1e-12);

    /* every pixel's centre ray comes back to that pixel through the matrices, and the
     * vertical angle between the top and bottom edge rays is the fov */
    int step = c->width / 7 > 0 ? c->width / 7 : 1;
    for (int j = 0; j < c->height; j += step)
        for (int i = 0; i < c->width; i += step) {
            core_camera_ray(c, i + 0.5, j + 0.5, o, d);
            CHECK_NEAR(dot(d, d), 1.0, 1e-12);
            CHECK(o[0] == c->eye[0] && o[1] == c->eye[1] && o[2] == c->eye[2], "origin at eye");
            for (double t = 0.5; t < 10.0; t *= 3.0) {
                double x[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
                project(c, x, &px, &py);
                CHECK(fabs(px - (i + 0.5)) < 1e-3 && fabs(py - (j + 0.5)) < 1e-3,
                      "pixel (%d,%d) t=%g projects to (%g,%g)", i, j, t, px, py);
            }
        }
    double o2[3], d2[3];
    core_camera_ray(c, 0.5 * c->width, 0.0, o, d);
    core_camera_ray(c, 0.5 * c->width, c->height, o2, d2);
    CHECK_NEAR(acos(dot(d, d2)) * 180.0 / M_PI, c->fov_deg, 1e-9);
    /* row 0 is at the top: its ray points more along up than the bottom row's */
    CHECK(dot(d, u) > dot(d2, u), "top row looks up: %g vs %g", dot(d, u), dot(d2, u));
    core_camera_ray(c, 0.0, 0.5 * c->height, o, d);
    CHECK(dot(d, r) < 0.0, "column 0 is on the left: d.r = %g", dot(d, r));
}

/* The aspect ratio against numbers worked out by hand, independent of camera.c: a ray and a
 * projection that share an inverted aspect still agree with each other, so check_camera's
 * round trip cannot see it. Eye (0,0,5) looking at the origin, fov 90 deg (tan 45 = 1),
 * 200 x 100 pixels (aspect 2): the plane z = 0 is 5 away, so the image spans x in [-10, 10]
 * and y in [-5, 5] there. */
static void check_aspect_by_hand(void)
{
    core_camera c = {.eye = {0, 0, 5},
                     .at = {0, 0, 0},
                     .up = {0, 1, 0},
                     .fov_deg = 90.0,
                     .width = 200,
                     .height = 100,
                     .znear = 1.0,
                     .zfar = 10.0};
    double px, py;
    double right[3] = {5, 0, 0}; /* half way to the right edge: pixel column 150 */
    project(&c, right, &px, &py);
    CHECK(fabs(px - 150.0) < 1e-4 && fabs(py - 50.0) < 1e-4,
          "aspect 2: (5,0,0) expected at pixel (150, 50), got (%g, %g)", px, py);
    double up[3] = {0, 2.5, 0}; /* half way to the top edge: pixel row 25 */
    project(&c, up, &px, &py);
    CHECK(fabs(px - 100.0) < 1e-4 && fabs(py - 25.0) < 1e-4,
          "aspect 2: (0,2.5,0) expected at pixel (100, 25), got (%g, %g)", px, py);
    float view[16], proj[16];
    core_camera_matrices(&c, view, proj);
    CHECK(fabs(proj[0] - 0.5) < 1e-7 && fabs(proj[5] - 1.0) < 1e-7,
          "aspect 2, fov 90: expected proj[0] = 1/(tan 45 * 2) = 0.5 and proj[5] = 1, got %g, %g",
          proj[0], proj[5]);
    /* the ray through pixel (150, 50) is (1, 0, -1)/sqrt 2: it meets z = 0 at x = 5 */
    double o[3], d[3];
    core_camera_ray(&c, 150.0, 50.0, o, d);
    CHECK(fabs(d[0] - M_SQRT1_2) < 1e-12 && fabs(d[1]) < 1e-12 && fabs(d[2] + M_SQRT1_2) < 1e-12,
          "pixel (150,50): expected direction (0.7071, 0, -0.7071), got (%g, %g, %g)", d[0], d[1],
          d[2]);
    /* the left and right edge rays span 2 atan(2) = 126.87 deg horizontally */
    double o2[3], d2[3];
    core_camera_ray(&c, 0.0, 50.0, o, d);
    core_camera_ray(&c, 200.0, 50.0, o2, d2);
    CHECK_NEAR(acos(dot(d, d2)) * 180.0 / M_PI, 2.0 * atan(2.0) * 180.0 / M_PI, 1e-9);
}

int main(int argc, char **argv)
{
    if (argc > 1 && strcmp(argv[1], "--help") == 0) {
        printf("usage: test_core_camera\n");
        return 0;
    }
    core_camera c = {.eye = {0.3, 0.8, 3.2},
                     .at = {0.1, -0.2, 0.0},
                     .up = {0, 1, 0},
                     .fov_deg = 40.0,
                     .width = 320,
                     .height = 200,
                     .znear = 0.1,
                     .zfar = 20.0};
    check_camera(&c);
    core_camera c2 = {.eye = {-4, 2, -1},
                      .at = {1, 1, 1},
                      .up = {0.2, 0.1, 1},
                      .fov_deg = 65.0,
                      .width = 97,
                      .height = 161,
                      .znear = 0.5,
                      .zfar = 50.0};
    check_camera(&c2);
    /* up parallel to the view direction still gives a valid basis */
    core_camera c3 = {.eye = {0, 5, 0},
                      .at = {0, 0, 0},
                      .up = {0, 1, 0},
                      .fov_deg = 30.0,
                      .width = 64,
                      .height = 64,
                      .znear = 0.1,
                      .zfar = 20.0};
    check_camera(&c3);

    /* default framing: the bounds' sphere lies inside the view and inside [znear, zfar] */
    core_camera fr = {.width = 256, .height = 128};
    float lo[3] = {-1.0f, -0.5f, 2.0f}, hi[3] = {3.0f, 1.5f, 2.5f};
    core_camera_frame_bounds(&fr, lo, hi);
    CHECK_NEAR(fr.fov_deg, 40.0, 0.0);
    check_camera(&fr);
    double cen[3] = {1.0, 0.5, 2.25}, rad = sqrt(4.0 + 1.0 + 0.0625);
    for (int k = 0; k < 3; k++)
        CHECK_NEAR(fr.at[k], cen[k], 1e-6);
    double f[3], r[3], u[3];
    core_camera_basis(&fr, f, r, u);
    double ec[3] = {cen[0] - fr.eye[0], cen[1] - fr.eye[1], cen[2] - fr.eye[2]};
    double dist = sqrt(dot(ec, ec));
    CHECK(dist * sin(20.0 * M_PI / 180.0) >= rad, "sphere fits the vertical fov: %g", dist);
    CHECK(fr.znear > 0.0 && fr.znear <= dist - rad, "znear %g before the sphere %g", fr.znear,
          dist - rad);
    CHECK(fr.zfar >= dist + rad, "zfar %g behind the sphere %g", fr.zfar, dist + rad);
    CHECK(fr.eye[1] > cen[1], "eye above the centre");

    check_aspect_by_hand();

    double v[3];
    CHECK(core_parse_vec3("1,-2.5,3e1", v) == 0 && v[0] == 1.0 && v[1] == -2.5 && v[2] == 30.0,
          "parse 1,-2.5,3e1");
    CHECK(core_parse_vec3("1,2", v) != 0, "two numbers rejected");
    CHECK(core_parse_vec3("1,2,3,4", v) != 0, "four numbers rejected");
    CHECK(core_parse_vec3("1,x,3", v) != 0, "non-number rejected");
    CHECK(core_parse_vec3("1,nan,3", v) != 0, "nan rejected");
    return test_finish("test_core_camera");
}
