/* test_aniso_kernel.c: the closed-form kernel of common/aniso/aniso_kernel.c against a
 * reference that takes the long way: a cyclic Jacobi eigen-decomposition (double, to 1e-15),
 * then G = Q diag(φ) Q^T with the axes rule of aniso.h applied to the sorted eigenvalues.
 *
 * - aniso_kernel_cov, and aniso_kernel_cov_batch (four at a time in AVX2), on random covariances
 * (random rotations; distinct, repeated, nearly repeated, clamped and all-equal eigenvalues; three
 * parameter sets) agrees with the reference to 2e-6 of the largest entry (float's rounding is
 * 6e-8);
 * - rank-deficient, tiny, non-finite covariances give I / R and say so, by either;
 * - aniso_compute on a fluid block with a free surface, a splash of loose points, a flat
 *   sheet (coplanar: degenerate) and neighbour-only walls agrees, node by node, with the reference
 * applied to sums taken by brute force in double (G to 1e-4 of 1/R; the same sparse and degenerate
 * counts; the smoothed centres to 1e-4 R), on one thread and on two.
 */
#include "aniso.h"
#include "aniso_test_util.h"
#include "check.h"
#include "jacobi_test_util.h"

#include <string.h>

static const float R = 0.02f, S = 0.01f; /* support radius 2 spacings, as the simulator's */

/* The reference kernel of covariance c (xx xy xz yy yz zz); returns 1 for degenerate. */
static int ref_kernel(const aniso_params *p, double Rd, const double c[6], double g[6])
{
    double a[3][3] = {{c[0], c[1], c[2]}, {c[1], c[3], c[4]}, {c[2], c[4], c[5]}}, e[3], v[3][3];
    jacobi3(a, e, v);
    int o[3] = {0, 1, 2};
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (e[o[j]] > e[o[i]]) {
                int t = o[i];
                o[i] = o[j], o[j] = t;
            }
    double e1 = e[o[0]], e3 = e[o[2]];
    if (!(e1 > 1e-12 * Rd * Rd) || !(e3 > 1e-5 * e1)) {
        g[0] = g[3] = g[5] = 1.0 / Rd;
        g[1] = g[2] = g[4] = 0.0;
        return 1;
    }
    double f[3];
    for (int k = 0; k < 3; k++) {
        f[k] = pow(e[o[k]] / e1, p->power);
        if (f[k] < 1.0 / p->ratio)
            f[k] = 1.0 / p->ratio;
    }
    double norm = p->volume ? cbrt(f[0] * f[1] * f[2]) : 1.0;
    static const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    for (int k = 0; k < 6; k++) {
        g[k] = 0.0;
        for (int t = 0; t < 3; t++)
            g[k] += norm / (Rd * p->scale * f[t]) * v[ij[k][0]][o[t]] * v[ij[k][1]][o[t]];
    }
    return 0;
}

/* C = Q diag(l) Q^T. */
static void cov_from(const double q[9], const double l[3], double c[6])
{
    static const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
    for (int k = 0; k < 6; k++) {
        c[k] = 0.0;
        for (int t = 0; t < 3; t++)
            c[k] += l[t] * q[3 * ij[k][0] + t] * q[3 * ij[k][1] + t];
    }
}

static void test_random_covariances(void)
{
    aniso_params ps[3];
    aniso_params_default(&ps[0]); /* power 2, ratio 4, volume */
    ps[1] = ps[0], ps[1].power = 1.0f, ps[1].ratio = 8.0f;
    ps[2] = ps[0], ps[2].power = 0.5f, ps[2].ratio = 16.0f, ps[2].volume = 0, ps[2].scale = 1.3f;
    enum { TRIALS = 3000 };
    static double cs[TRIALS][6], refs[TRIALS][6];
    static float gb[TRIALS][6];
    static uint8_t degb[TRIALS];
    uint64_t rng = 19;
    double worst = 0.0, worst_b = 0.0;
    int worst_case = -1, count = 0, degenerate = 0, degenerate_b = 0;
    for (int pi = 0; pi < 3; pi++) {
        for (int trial = 0; trial < TRIALS; trial++) {
            double q[9], l[3], s = (double)S * S * (0.1 + check_urand(&rng));
            aniso_random_rotation(&rng, q);
            int kind = trial % 8;
            for (int k = 0; k < 3; k++)
                l[k] = s * (0.02 + check_urand(&rng));
            switch (kind) {
            case 1:
                l[1] = l[0];
                break; /* a repeated pair */
            case 2:
                l[2] = l[1] * (1.0 + 1e-9);
                break; /* nearly repeated */
            case 3:
                l[1] = l[2] = l[0];
                break; /* a sphere */
            case 4:
                l[1] = l[0] * (1.0 + 3e-7);
                break; /* nearly */
            case 5:
                l[1] = l[0] * (1.0 - 1e-10), l[2] = l[0] * (1.0 + 2e-10);
                break;
            case 6:
                l[2] = l[0] * 1e-3;
                break; /* clamped hard */
            case 7:
                l[0] = s, l[1] = 0.9 * s, l[2] = 0.6 * s;
                break; /* near the surface's */
            }
            double c[6], gr[6];
            cov_from(q, l, c);
            float g[6];
            int d = aniso_kernel_cov(&ps[pi], R, c, g);
            int dr = ref_kernel(&ps[pi], R, c, gr);
            CHECK(d == dr, "case %d/%d: degenerate %d, reference %d", pi, trial, d, dr);
            degenerate += d;
            double big = 0.0, err = 0.0;
            for (int k = 0; k < 6; k++) {
                big = fmax(big, fabs(gr[k]));
                err = fmax(err, fabs(g[k] - gr[k]));
            }
            if (err / big > worst)
                worst = err / big, worst_case = trial;
            count++;
            memcpy(cs[trial], c, sizeof c);
            memcpy(refs[trial], gr, sizeof gr);
        }
        /* the batch (four at a time where the build has AVX2) on the same covariances */
        degenerate_b +=
            aniso_kernel_cov_batch(&ps[pi], R, TRIALS, (const double(*)[6])cs, gb, degb);
        for (int trial = 0; trial < TRIALS; trial++) {
            double big = 0.0, err = 0.0;
            for (int k = 0; k < 6; k++) {
                big = fmax(big, fabs(refs[trial][k]));
                err = fmax(err, fabs(gb[trial][k] - refs[trial][k]));
            }
            worst_b = fmax(worst_b, err / big);
        }
    }
    CHECK(worst_b < 2e-6, "batch against Jacobi: expected within 2e-6, worst %.3g", worst_b);
    CHECK(degenerate_b == 0, "batch: %d random full-rank covariances called degenerate",
          degenerate_b);
    CHECK(worst < 2e-6, "closed form against Jacobi: expected within 2e-6, worst %.3g (trial %d)",
          worst, worst_case);
    CHECK(degenerate == 0, "random full-rank covariances: %d called degenerate", degenerate);
    printf("closed form against Jacobi: %d covariances, worst relative difference %.3g (one by "
           "one), %.3g (batch)\n",
           count, worst, worst_b);
}

static void test_degenerate_covariances(void)
{
    aniso_params p;
    aniso_params_default(&p);
    uint64_t rng = 5;
    double q[9];
    aniso_random_rotation(&rng, q);
    double s = (double)S * S;
    const double cases[][3] = {
        {s, s, 0.0},      {s, 0.3 * s, 0.0},     {s, 0.0, 0.0},          {0.0, 0.0, 0.0},
        {s, s, 1e-7 * s}, {1e-30, 1e-30, 1e-30}, {s, 0.5 * s, -1e-3 * s}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double c[6];
        cov_from(q, cases[i], c);
        float g[6];
        int d = aniso_kernel_cov(&p, R, c, g);
        CHECK(d == 1, "rank-deficient case %zu: expected degenerate, got %d", i, d);
        CHECK(g[0] == 1.0f / R && g[3] == 1.0f / R && g[5] == 1.0f / R && g[1] == 0.0f &&
                  g[2] == 0.0f && g[4] == 0.0f,
              "case %zu: expected I / R, got %g %g %g %g %g %g", i, (double)g[0], (double)g[1],
              (double)g[2], (double)g[3], (double)g[4], (double)g[5]);
    }
    enum { NC = sizeof cases / sizeof cases[0] };
    double cb[NC + 2][6];
    for (size_t i = 0; i < NC; i++)
        cov_from(q, cases[i], cb[i]);
    const double nonfinite[2][6] = {{s, 0, 0, s, 0, NAN}, {s, 0, 0, s, 0, INFINITY}};
    memcpy(cb[NC], nonfinite, sizeof nonfinite);
    float gb[NC + 2][6];
    uint8_t deg[NC + 2];
    int nd = aniso_kernel_cov_batch(&p, R, NC + 2, (const double(*)[6])cb, gb, deg);
    CHECK(nd == NC + 2, "batch: expected all %d degenerate, got %d", (int)NC + 2, nd);
    for (size_t i = 0; i < NC + 2; i++)
        CHECK(deg[i] == 1 && gb[i][0] == 1.0f / R && gb[i][3] == 1.0f / R && gb[i][5] == 1.0f / R &&
                  gb[i][1] == 0.0f && gb[i][2] == 0.0f && gb[i][4] == 0.0f,
              "batch case %zu: expected I / R and flagged, got flag %d, %g %g %g", i, deg[i],
              (double)gb[i][0], (double)gb[i][1], (double)gb[i][3]);
    double c[6] = {s, 0, 0, s, 0, NAN};
    float g[6];
    CHECK(aniso_kernel_cov(&p, R, c, g) == 1 && g[5] == 1.0f / R, "NaN covariance: not I / R");
    c[5] = INFINITY;
    CHECK(aniso_kernel_cov(&p, R, c, g) == 1 && g[5] == 1.0f / R, "infinite covariance: not I / R");
}

/* Points: a block of fluid (free top), loose points above it, and a wall layer (neighbour
 * only) under it. */
static uint32_t scene(float *pos, uint32_t *n_fluid, uint64_t *rng)
{
    uint32_t n = 0;
    for (int k = 0; k < 12; k++)
        for (int j = 0; j < 7; j++)
            for (int i = 0; i < 14; i++) {
                pos[3 * n + 0] = S * (i + 0.3f * (float)(check_urand(rng) - 0.5));
                pos[3 * n + 1] = S * (j + 0.3f * (float)(check_urand(rng) - 0.5));
                pos[3 * n + 2] = S * (k + 0.3f * (float)(check_urand(rng) - 0.5));
                n++;
            }
    for (int i = 0; i < 150; i++) { /* a splash: sparse neighbourhoods, and some not */
        pos[3 * n + 0] = S * (float)(14.0 * check_urand(rng));
        pos[3 * n + 1] = S * (float)(7.5 + 4.0 * check_urand(rng));
        pos[3 * n + 2] = S * (float)(12.0 * check_urand(rng));
        n++;
    }
    for (int j = 0; j < 10; j++) /* a sheet in the plane y = 20 S: degenerate */
        for (int i = 0; i < 10; i++) {
            pos[3 * n + 0] = S * (0.5f * i + 0.1f * (float)check_urand(rng));
            pos[3 * n + 1] = 20.0f * S;
            pos[3 * n + 2] = S * (0.5f * j + 0.1f * (float)check_urand(rng));
            n++;
        }
    *n_fluid = n;
    for (int k = -1; k < 13; k++) /* the floor: two layers below */
        for (int j = -2; j < 0; j++)
            for (int i = -1; i < 15; i++) {
                pos[3 * n + 0] = S * i, pos[3 * n + 1] = S * j, pos[3 * n + 2] = S * k;
                n++;
            }
    return n;
}

static void test_compute_against_reference(void)
{
    enum { CAP = 14 * 7 * 12 + 150 + 100 + 16 * 2 * 14 };
    static float pos[3 * CAP], G[6 * CAP], cen[3 * CAP], G1[6 * CAP];
    uint64_t rng = 23;
    uint32_t n, n_all = scene(pos, &n, &rng);
    aniso_params p;
    aniso_params_default(&p);
    p.lambda = 0.9f;
    aniso_stats st;
    CHECK(aniso_compute(&p, pos, 3, n, n_all, R, NULL, NULL, 0, G, cen, &st) == 0, "compute");
    const double r = (double)p.radius * R;
    uint32_t sparse = 0, degenerate = 0, aniso = 0;
    double worst_g = 0.0, worst_c = 0.0;
    int mismatched = 0;
    for (uint32_t i = 0; i < n; i++) {
        double W = 0.0, d[3] = {0}, dd[6] = {0};
        int count = 0;
        for (uint32_t j = 0; j < n_all; j++) {
            double e[3] = {pos[3 * j] - (double)pos[3 * i], pos[3 * j + 1] - (double)pos[3 * i + 1],
                           pos[3 * j + 2] - (double)pos[3 * i + 2]};
            double l = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / r;
            if (!(l < 1.0))
                continue;
            double w = 1.0 - l * l * l;
            W += w, count++;
            for (int a = 0; a < 3; a++)
                d[a] += w * e[a];
            dd[0] += w * e[0] * e[0], dd[1] += w * e[0] * e[1], dd[2] += w * e[0] * e[2];
            dd[3] += w * e[1] * e[1], dd[4] += w * e[1] * e[2], dd[5] += w * e[2] * e[2];
        }
        double gr[6], m[3] = {0, 0, 0};
        int kind;
        if (count - 1 < p.min_neighbours) {
            gr[0] = gr[3] = gr[5] = 1.0 / (p.sparse * (double)R);
            gr[1] = gr[2] = gr[4] = 0.0;
            kind = 1;
        } else {
            for (int a = 0; a < 3; a++)
                m[a] = d[a] / W;
            static const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
            double c[6];
            for (int k = 0; k < 6; k++)
                c[k] = dd[k] / W - m[ij[k][0]] * m[ij[k][1]];
            kind = ref_kernel(&p, R, c, gr) ? 2 : 0;
            if (kind)
                m[0] = m[1] = m[2] = 0.0;
        }
        sparse += kind == 1, degenerate += kind == 2, aniso += kind == 0;
        double err = 0.0;
        for (int k = 0; k < 6; k++)
            err = fmax(err, fabs(G[6 * i + k] - gr[k]) * R);
        if (err > 1e-4)
            mismatched++;
        worst_g = fmax(worst_g, err);
        for (int a = 0; a < 3; a++)
            worst_c = fmax(worst_c, fabs(cen[3 * i + a] - (pos[3 * i + a] + p.lambda * m[a])) / R);
    }
    CHECK(aniso > n / 2 && sparse > 10 && degenerate > 10,
          "scene: expected most nodes anisotropic, some sparse and some degenerate, got %u "
          "aniso, %u sparse, %u degenerate",
          aniso, sparse, degenerate);
    CHECK(mismatched == 0, "%d of %u nodes off the reference by > 1e-4 / R (worst %.3g)",
          mismatched, n, worst_g);
    CHECK(worst_c < 1e-4, "smoothed centres: worst %.3g R off the reference", worst_c);
    CHECK(st.sparse == sparse && st.degenerate == degenerate,
          "counts: sparse %u (reference %u), degenerate %u (reference %u)", st.sparse, sparse,
          st.degenerate, degenerate);
    p.threads = 1;
    CHECK(aniso_compute(&p, pos, 3, n, n_all, R, NULL, NULL, 0, G1, NULL, NULL) == 0, "1 thread");
    CHECK(!memcmp(G, G1, 6 * (size_t)n * sizeof *G), "1 thread and 2 threads differ");
    printf("aniso_compute against brute force + Jacobi: %u nodes (%u aniso, %u sparse, %u "
           "degenerate), worst |dG| R %.3g, centres %.3g R\n",
           n, aniso, sparse, degenerate, worst_g, worst_c);
}

int main(void)
{
    test_random_covariances();
    test_degenerate_covariances();
    test_compute_against_reference();
    return test_finish("test_aniso_kernel");
}
