/* test_sim_kernels.c: the Müller 2003 kernels' normalisation, symmetry and support.
 *
 * On a cubic lattice of spacing s around a point, sum_j W(x - x_j) s^3 approximates the
 * kernel's integral. The lattice is fine (h = 4 s) so the quadrature error (about 1e-5 there)
 * is far below the 1e-3 the check allows; a wrong constant is off by O(1). The same for the
 * integrals of |grad W_spiky| (6 / h) and lap W_visc (15 / h^2), derived in the comments. */
#include "check.h"
#include "kernels.h"

static double lattice_sum(const sph_kernels *k, double s, const double off[3], int which,
                          double grad[3])
{
    int m = (int)(k->h / s) + 2;
    double sum = 0.0, v = s * s * s;
    if (grad)
        grad[0] = grad[1] = grad[2] = 0.0;
    for (int i = -m; i <= m; i++)
        for (int j = -m; j <= m; j++)
            for (int l = -m; l <= m; l++) {
                /* d = x - x_j, x = off, x_j on the lattice */
                float d[3] = {(float)(off[0] - i * s), (float)(off[1] - j * s),
                              (float)(off[2] - l * s)};
                float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                float r = sqrtf(r2);
                if (which == 0) {
                    sum += sph_w_poly6(k, r2) * v;
                    if (grad) {
                        float g = sph_poly6_grad_factor(k, r2);
                        for (int a = 0; a < 3; a++)
                            grad[a] += g * d[a] * v;
                    }
                } else if (which == 1) {
                    float g = sph_spiky_grad_factor(k, r);
                    sum += fabsf(g) * r * v;
                    if (grad)
                        for (int a = 0; a < 3; a++)
                            grad[a] += g * d[a] * v;
                } else {
                    sum += sph_lap_visc(k, r) * v;
                }
            }
    return sum;
}

int main(void)
{
    const float h = 0.1f;
    sph_kernels k;
    sph_kernels_init(&k, h);
    const double s = h / 4.0;
    const double centre[3] = {0, 0, 0}, offp[3] = {0.31 * s, -0.17 * s, 0.42 * s};

    /* poly6 integrates to 1. */
    CHECK_NEAR(lattice_sum(&k, s, centre, 0, NULL), 1.0, 1e-3);
    CHECK_NEAR(lattice_sum(&k, s, offp, 0, NULL), 1.0, 1e-3);
    /* |grad W_spiky| integrates to 4 pi 45/(pi h^6) int_0^h (h-r)^2 r^2 dr = 6 / h. */
    CHECK_NEAR(lattice_sum(&k, s, offp, 1, NULL) * h / 6.0, 1.0, 1e-3);
    /* lap W_visc integrates to 4 pi 45/(pi h^6) int_0^h (h-r) r^2 dr = 15 / h^2. */
    CHECK_NEAR(lattice_sum(&k, s, offp, 2, NULL) * h * h / 15.0, 1.0, 1e-3);

    /* Gradients sum to zero by symmetry about a lattice point: only float rounding is left,
     * so compare with the sum of magnitudes (6 / h for spiky) times a few float epsilons. */
    double g[3];
    lattice_sum(&k, s, centre, 1, g);
    for (int a = 0; a < 3; a++)
        CHECK(fabs(g[a]) < 1e-5 * 6.0 / h, "spiky gradient sum axis %d: expected ~0, got %g", a,
              g[a]);
    lattice_sum(&k, s, centre, 0, g);
    for (int a = 0; a < 3; a++)
        CHECK(fabs(g[a]) < 1e-5 / h, "poly6 gradient sum axis %d: expected ~0, got %g", a, g[a]);

    /* All kernels vanish at and beyond h, and are positive just inside. */
    const float rs[] = {h, 1.0001f * h, 1.5f * h, 10.0f * h};
    for (unsigned q = 0; q < sizeof rs / sizeof rs[0]; q++) {
        float r = rs[q];
        CHECK(sph_w_poly6(&k, r * r) == 0.0f, "poly6(%g h) = %g, expected 0", r / h,
              sph_w_poly6(&k, r * r));
        CHECK(sph_poly6_grad_factor(&k, r * r) == 0.0f, "poly6 grad(%g h) != 0", r / h);
        CHECK(sph_lap_poly6(&k, r * r) == 0.0f, "poly6 lap(%g h) != 0", r / h);
        CHECK(sph_spiky_grad_factor(&k, r) == 0.0f, "spiky grad(%g h) != 0", r / h);
        CHECK(sph_lap_visc(&k, r) == 0.0f, "visc lap(%g h) != 0", r / h);
    }
    float in = 0.999f * h;
    CHECK(sph_w_poly6(&k, in * in) > 0.0f, "poly6 just inside h should be > 0");
    CHECK(sph_spiky_grad_factor(&k, in) < 0.0f, "spiky grad just inside h should point inwards");
    CHECK(sph_lap_visc(&k, in) > 0.0f, "visc lap just inside h should be > 0");

    /* The spiky gradient factor is the derivative of 15/(pi h^6)(h - r)^3, divided by r. */
    const double pi = 3.14159265358979323846;
    for (double r = 0.1 * h; r < h; r += 0.2 * h) {
        double e = 1e-6 * h;
        double wp = 15.0 / (pi * pow(h, 6)) * pow(h - (r + e), 3);
        double wm = 15.0 / (pi * pow(h, 6)) * pow(h - (r - e), 3);
        double dwdr = (wp - wm) / (2 * e);
        CHECK_NEAR(sph_spiky_grad_factor(&k, (float)r) * r / dwdr, 1.0, 1e-3);
    }
    return test_finish("test_sim_kernels");
}
