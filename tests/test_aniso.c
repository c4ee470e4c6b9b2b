/* test_aniso.c: the anisotropic kernels (common/aniso/aniso.h) and the frame's checks of
 * them (frame.h's FRAME_E_ANISO).
 *
 * Expected values come from geometry, not from a run: a node inside a lattice has a
 * near-isotropic covariance, so its kernel is the ball of radius scale R; a node on a flat
 * top face has its short axis vertical; sparse, coincident, collinear and coplanar
 * neighbourhoods get the isotropic kernels the header promises; the grid and the caller's
 * lists, one thread or two, give the same matrices. */
#include "aniso.h"
#include "check.h"
#include "frame.h"
#include "jacobi_test_util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const float R = 0.02f, S = 0.01f; /* support radius 2 spacings, as the simulator's */

/* A box lattice nx x ny x nz at spacing S with a little jitter, 3 floats a point. */
static uint32_t lattice(float *pos, int nx, int ny, int nz, float jitter, uint64_t *seed)
{
    uint32_t n = 0;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                pos[3 * n + 0] = S * (i + jitter * (float)(check_urand(seed) - 0.5));
                pos[3 * n + 1] = S * (j + jitter * (float)(check_urand(seed) - 0.5));
                pos[3 * n + 2] = S * (k + jitter * (float)(check_urand(seed) - 0.5));
                n++;
            }
    return n;
}

/* G's eigenvalues via the frame's own check being passed, and G applied to unit axes. */
static double quad(const float *g, double x, double y, double z)
{ /* |G v|^2 */
    double gx = g[0] * x + g[1] * y + g[2] * z, gy = g[1] * x + g[3] * y + g[4] * z,
           gz = g[2] * x + g[4] * y + g[5] * z;
    return gx * gx + gy * gy + gz * gz;
}

static int all_valid(const float *G, uint32_t n, uint32_t *bad)
{
    for (uint32_t i = 0; i < n; i++)
        if (frame_aniso_check(G + 6 * (size_t)i, NULL, 0)) {
            *bad = i;
            return 0;
        }
    return 1;
}

static void test_lattice(void)
{
    enum { NX = 14, NY = 10, NZ = 14 };
    static float pos[3 * NX * NY * NZ], G[6 * NX * NY * NZ], G2[6 * NX * NY * NZ];
    static float c[3 * NX * NY * NZ];
    uint64_t seed = 7;
    uint32_t n = lattice(pos, NX, NY, NZ, 0.2f, &seed);
    aniso_params p;
    aniso_params_default(&p);
    p.lambda = 0.5f;
    aniso_stats st;
    CHECK(aniso_compute(&p, pos, 3, n, n, R, NULL, NULL, 0, G, c, &st) == 0, "compute failed");
    uint32_t bad = 0;
    CHECK(all_valid(G, n, &bad), "node %u: matrix fails frame_aniso_check", bad);
    CHECK(st.degenerate == 0, "expected no degenerate node in a jittered lattice, got %u",
          st.degenerate);
    /* the centre node: the ball of radius scale R, within the jitter's anisotropy */
    uint32_t mid = (uint32_t)((NZ / 2 * NY + NY / 2) * NX + NX / 2);
    double want = 1.0 / (p.scale * R);
    const float *g = G + 6 * mid;
    for (int a = 0; a < 6; a++) {
        double w = (a == 0 || a == 3 || a == 5) ? want : 0.0;
        CHECK(fabs(g[a] - w) < 0.15 * want, "interior G[%d]: expected %.4g, got %.4g", a, w,
              (double)g[a]);
    }
    /* a node in the middle of the top face (y = max): shortest axis vertical, i.e. |G e_y|
     * is the largest of the three, and its centre moved down (into the fluid) by smoothing */
    uint32_t top = (uint32_t)((NZ / 2 * NY + NY - 1) * NX + NX / 2);
    g = G + 6 * top;
    double qx = quad(g, 1, 0, 0), qy = quad(g, 0, 1, 0), qz = quad(g, 0, 0, 1);
    CHECK(qy > 4.0 * qx && qy > 4.0 * qz,
          "top face: expected |G e_y|^2 >> x, z; got %.4g %.4g %.4g", qy, qx, qz);
    CHECK(c[3 * top + 1] < pos[3 * top + 1] - 0.05f * S,
          "top centre: expected below %.5f, got %.5f", (double)pos[3 * top + 1],
          (double)c[3 * top + 1]);
    CHECK(fabs(c[3 * mid + 1] - pos[3 * mid + 1]) < 0.1f * S, "interior centre moved %.5f",
          (double)(c[3 * mid + 1] - pos[3 * mid + 1]));

    /* two threads, and the caller's lists (brute force, a larger radius), give the same */
    p.threads = 1;
    CHECK(aniso_compute(&p, pos, 3, n, n, R, NULL, NULL, 0, G2, NULL, NULL) == 0, "1 thread");
    CHECK(!memcmp(G, G2, sizeof G), "1 thread and 2 threads differ");
    uint32_t *start = malloc((n + 1) * sizeof *start), *idx = malloc((size_t)n * n * sizeof *idx);
    float lr = 1.1f * p.radius * R;
    start[0] = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t m = start[i];
        for (uint32_t j = 0; j < n; j++) {
            float dx = pos[3 * j] - pos[3 * i], dy = pos[3 * j + 1] - pos[3 * i + 1],
                  dz = pos[3 * j + 2] - pos[3 * i + 2];
            if (j != i && dx * dx + dy * dy + dz * dz < lr * lr)
                idx[m++] = j;
        }
        start[i + 1] = m;
    }
    aniso_stats st2;
    CHECK(aniso_compute(&p, pos, 3, n, n, R, start, idx, lr, G2, NULL, &st2) == 0, "lists");
    double worst = 0;
    for (size_t k = 0; k < 6 * (size_t)n; k++)
        worst = fmax(worst, fabs(G[k] - G2[k]) * R);
    CHECK(worst < 1e-3, "grid and lists: expected the same G, worst |dG| R = %.3g", worst);
    CHECK(st2.sparse == st.sparse && st2.degenerate == st.degenerate,
          "grid and lists: sparse %u/%u degenerate %u/%u", st.sparse, st2.sparse, st.degenerate,
          st2.degenerate);
    /* lists shorter than r are not used: the grid's answer */
    CHECK(aniso_compute(&p, pos, 3, n, n, R, start, idx, 0.5f * R, G2, NULL, NULL) == 0, "short");
    CHECK(!memcmp(G, G2, sizeof G), "lists shorter than r: expected the grid's matrices");
    free(start), free(idx);
}

/* Neighbourhoods the method cannot handle, and sparse ones. */
static void test_degenerate(void)
{
    static float pos[3 * 400], G[6 * 400];
    aniso_params p;
    aniso_params_default(&p);
    aniso_stats st;
    uint32_t bad = 0;
    /* 40 coincident points */
    for (int i = 0; i < 40; i++)
        pos[3 * i] = pos[3 * i + 1] = pos[3 * i + 2] = 0.5f;
    CHECK(aniso_compute(&p, pos, 3, 40, 40, R, NULL, NULL, 0, G, NULL, &st) == 0, "coincident");
    CHECK(st.degenerate == 40, "coincident: expected 40 degenerate, got %u", st.degenerate);
    CHECK(fabs(G[0] - 1.0 / R) < 1e-3 / R && G[1] == 0.0f, "coincident: expected I/R, got %g %g",
          (double)G[0], (double)G[1]);
    /* collinear: 60 points on a tilted line, spacing S/4 */
    for (int i = 0; i < 60; i++) {
        pos[3 * i] = 0.1f + 0.25f * S * i * 0.6f;
        pos[3 * i + 1] = 0.2f + 0.25f * S * i * 0.8f;
        pos[3 * i + 2] = 0.3f;
    }
    CHECK(aniso_compute(&p, pos, 3, 60, 60, R, NULL, NULL, 0, G, NULL, &st) == 0, "collinear");
    CHECK(st.sparse + st.degenerate == 60, "collinear: expected all 60 isotropic, got %u + %u",
          st.sparse, st.degenerate);
    CHECK(all_valid(G, 60, &bad), "collinear: node %u invalid", bad);
    /* coplanar: a 20 x 20 sheet in a tilted plane, spacing S/2 */
    uint32_t n = 0;
    for (int j = 0; j < 20; j++)
        for (int i = 0; i < 20; i++, n++) {
            float u = 0.5f * S * i, v = 0.5f * S * j;
            pos[3 * n] = u;
            pos[3 * n + 1] = 0.6f * v;
            pos[3 * n + 2] = 0.8f * v;
        }
    CHECK(aniso_compute(&p, pos, 3, n, n, R, NULL, NULL, 0, G, NULL, &st) == 0, "coplanar");
    CHECK(st.sparse + st.degenerate == n && st.degenerate > 0,
          "coplanar: expected all %u isotropic (some degenerate), got %u + %u", n, st.sparse,
          st.degenerate);
    CHECK(all_valid(G, n, &bad), "coplanar: node %u invalid", bad);
    /* 1-3 neighbours: sparse, radius k_n R */
    for (int k = 1; k <= 4; k++) {
        for (int i = 0; i < k; i++) {
            pos[3 * i] = 0.3f * S * i;
            pos[3 * i + 1] = 0.1f * S * i * i;
            pos[3 * i + 2] = 0.0f;
        }
        CHECK(aniso_compute(&p, pos, 3, (uint32_t)k, (uint32_t)k, R, NULL, NULL, 0, G, NULL, &st) ==
                  0,
              "few");
        CHECK(st.sparse == (uint32_t)k, "%d points: expected all sparse, got %u", k, st.sparse);
        CHECK(fabs(G[0] - 1.0 / (p.sparse * R)) < 1e-3 / R, "%d points: G_xx %g, expected %g", k,
              (double)G[0], 1.0 / (p.sparse * R));
        CHECK(all_valid(G, (uint32_t)k, &bad), "%d points: node %u invalid", k, bad);
    }
    /* a stray node far away (the grid grows its cells) and a dense cluster */
    uint64_t seed = 3;
    for (int i = 0; i < 399; i++)
        for (int a = 0; a < 3; a++)
            pos[3 * i + a] = 1.5f * S * (float)check_urand(&seed) * (a == 1 ? 0.2f : 2.0f);
    pos[3 * 399] = 1e4f, pos[3 * 399 + 1] = -1e4f, pos[3 * 399 + 2] = 3e3f;
    CHECK(aniso_compute(&p, pos, 3, 400, 400, R, NULL, NULL, 0, G, NULL, &st) == 0, "stray");
    CHECK(all_valid(G, 400, &bad), "cluster: node %u invalid", bad);
    CHECK(st.sparse >= 1, "stray node: expected sparse, got %u sparse", st.sparse);
    aniso_compute(&p, pos, 3, 0, 0, R, NULL, NULL, 0, G, NULL, &st);
    CHECK(st.nodes == 0, "no nodes: %u", st.nodes);
}

/* Neighbour-only points (a simulator's walls): the fluid's top layer under a "wall" of
 * such points has a full neighbourhood, so its kernel is round, not flattened. */
static void test_neighbour_only(void)
{
    enum { NX = 12, NY = 5, NZ = 12 };
    static float pos[3 * NX * 2 * NY * NZ], G[6 * NX * NY * NZ];
    uint64_t seed = 11;
    uint32_t n = lattice(pos, NX, NY, NZ, 0.1f, &seed);
    uint32_t m = lattice(pos + 3 * n, NX, NY, NZ, 0.1f, &seed);
    for (uint32_t i = n; i < n + m; i++)
        pos[3 * i + 1] += NY * S; /* the second block above the first */
    aniso_params p;
    aniso_params_default(&p);
    uint32_t top = (uint32_t)((NZ / 2 * NY + NY - 1) * NX + NX / 2);
    CHECK(aniso_compute(&p, pos, 3, n, n, R, NULL, NULL, 0, G, NULL, NULL) == 0, "alone");
    const float *g = G + 6 * top;
    double flat = quad(g, 0, 1, 0) / quad(g, 1, 0, 0);
    CHECK(flat > 4.0, "free top: expected |G e_y|^2 / |G e_x|^2 > 4, got %.3g", flat);
    CHECK(aniso_compute(&p, pos, 3, n, n + m, R, NULL, NULL, 0, G, NULL, NULL) == 0, "walled");
    double round = quad(g, 0, 1, 0) / quad(g, 1, 0, 0);
    CHECK(round < 1.5 && round > 1 / 1.5,
          "top under a wall: expected a round kernel (ratio "
          "near 1), got %.3g",
          round);
    CHECK(aniso_compute(&p, pos, 3, n, n - 1, R, NULL, NULL, 0, G, NULL, NULL) == -EINVAL,
          "n_all < n accepted");
}

static void test_params(void)
{
    aniso_params p;
    aniso_params_default(&p);
    CHECK(aniso_params_check(&p) == 0, "defaults invalid");
    char bad[64] = "";
    CHECK(aniso_params_parse(&p, "radius=2,lambda=0.9,ratio=8", bad, sizeof bad) == 0, "parse: %s",
          bad);
    CHECK(p.radius == 2.0f && p.lambda == 0.9f && p.ratio == 8.0f, "parse: got %g %g %g",
          (double)p.radius, (double)p.lambda, (double)p.ratio);
    CHECK(aniso_params_parse(&p, "ratio=40", bad, sizeof bad) == -EINVAL,
          "ratio beyond the frame's bound accepted");
    CHECK(aniso_params_parse(&p, "colour=2", bad, sizeof bad) == -EINVAL &&
              !strcmp(bad, "colour=2"),
          "unknown key: got '%s'", bad);
    CHECK(p.ratio == 8.0f, "a failed parse changed the params");
    float pos[3] = {0};
    float G[6];
    p.threads = 0;
    CHECK(aniso_compute(&p, pos, 3, 1, 1, R, NULL, NULL, 0, G, NULL, NULL) == -EINVAL, "threads 0");
}

/* The frame refuses bad matrices, names the node, and says what is wrong. */
static void test_frame_checks(void)
{
    frame *f = frame_create(4);
    f->hdr.node_count = 4;
    f->hdr.threshold = 0.4f;
    f->hdr.radius = R;
    for (int i = 0; i < 4; i++)
        f->nodes[i] = (frame_node){0.01f * i, 0, 0, R};
    float *g;
    CHECK(frame_array_add(f, FRAME_ARRAY_ANISO, "1/m", 6, &g) == 0, "add aniso");
    for (int i = 0; i < 4; i++)
        aniso_isotropic(g + 6 * i, R);
    uint32_t bad = 0;
    CHECK(frame_validate(f, &bad) == 0, "isotropic matrices refused");
    /* a pancake of ratio 16 passes; 17 does not */
    g[6 * 2 + 5] = 16.0f / R;
    CHECK(frame_validate(f, &bad) == 0, "kappa 16 refused");
    g[6 * 2 + 5] = 17.0f / R;
    CHECK(frame_validate(f, &bad) == FRAME_E_ANISO && bad == 2,
          "kappa 17: expected FRAME_E_ANISO at node 2, got %d at %u", frame_validate(f, &bad), bad);
    char why[96] = "";
    CHECK(frame_aniso_check(g + 12, why, sizeof why) == FRAME_E_ANISO && strstr(why, "condition"),
          "why: '%s'", why);
    aniso_isotropic(g + 12, R);
    /* indefinite: an off-diagonal larger than the diagonal */
    g[6 * 3 + 1] = 2.0f / R;
    CHECK(frame_validate(f, &bad) == FRAME_E_ANISO && bad == 3, "indefinite: got %u", bad);
    CHECK(frame_aniso_check(g + 18, why, sizeof why) == FRAME_E_ANISO &&
              strstr(why, "not positive definite"),
          "why: '%s'", why);
    /* the wire: encode the bad frame, decode and check refuse it */
    size_t cap = frame_encoded_size(f);
    unsigned char *buf = malloc(cap);
    long len = frame_encode(f, buf, cap);
    frame *d = frame_create(1);
    frame_header h;
    CHECK(frame_decode(d, buf, (size_t)len) == FRAME_E_ANISO, "decode accepted a bad matrix");
    CHECK(frame_wire_check(buf, (size_t)len, &h) == FRAME_E_ANISO, "wire check accepted it");
    aniso_isotropic(g + 18, R);
    len = frame_encode(f, buf, cap);
    CHECK(frame_decode(d, buf, (size_t)len) == 0, "decode refused good matrices");
    CHECK(frame_wire_check(buf, (size_t)len, &h) == 0, "wire check refused good matrices");
    /* a negative definite diagonal, a zero matrix */
    g[0] = -1.0f / R;
    CHECK(frame_validate(f, &bad) == FRAME_E_ANISO && bad == 0, "negative: got %u", bad);
    memset(g, 0, 6 * sizeof *g);
    CHECK(frame_validate(f, &bad) == FRAME_E_ANISO && bad == 0, "zero matrix: got %u", bad);
    /* an "aniso" array of 3 components is a bad array */
    frame_array_remove(f, FRAME_ARRAY_ANISO);
    CHECK(frame_array_add(f, FRAME_ARRAY_ANISO, "1/m", 3, &g) == 0, "add 3");
    for (int i = 0; i < 12; i++)
        g[i] = 1.0f;
    CHECK(frame_validate(f, &bad) == FRAME_E_ARRAY, "3-component aniso accepted");
    free(buf);
    frame_destroy(d);
    frame_destroy(f);
}

/* frame_aniso_check's verdict against the eigenvalues (Jacobi, above) on random symmetric
 * matrices: rotated, with semi-axes (a, a, b), (a, b, b) and three random ones, conditions
 * 1 to 24 and a few indefinite or nearly singular. The check takes a shortcut for the
 * matrices it can prove fine without eigenvalues (frame.c's sym3_surely_fine): it must give
 * the verdict of kappa <= FRAME_ANISO_MAX_COND and positive definite for every matrix
 * further than 1e-5 from either limit, and the same message as before for a refusal. */
static void test_frame_check_verdicts(void)
{
    uint64_t seed = 20261224;
    int wrong = 0, near = 0, fine = 0, bad = 0;
    for (int it = 0; it < 200000; it++) {
        double ev[3], kappa = 1.0 + 23.0 * check_urand(&seed),
                      a0 = 0.5 + 100.0 * check_urand(&seed);
        int shape = it % 4;
        ev[0] = a0;
        ev[1] = shape == 0   ? a0
                : shape == 1 ? a0 / kappa
                             : a0 / (1.0 + (kappa - 1.0) * check_urand(&seed));
        ev[2] = a0 / kappa;
        if (it % 97 == 0)
            ev[2] = -ev[2] * check_urand(&seed); /* indefinite */
        if (it % 89 == 0)
            ev[2] = a0 * 1e-10 * check_urand(&seed); /* nearly singular */
        /* a random rotation from a random unit quaternion */
        double q[4], qn = 0.0;
        for (int k = 0; k < 4; k++) {
            q[k] = check_urand(&seed) - 0.5;
            qn += q[k] * q[k];
        }
        qn = sqrt(qn);
        double w = q[0] / qn, x = q[1] / qn, y = q[2] / qn, z = q[3] / qn;
        double rm[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
        const int ij[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
        float g[6];
        double gd[6], e[3];
        for (int c = 0; c < 6; c++) {
            double v = 0.0;
            for (int k = 0; k < 3; k++)
                v += rm[ij[c][0]][k] * ev[k] * rm[ij[c][1]][k];
            g[c] = (float)v;
            gd[c] = g[c]; /* the float matrix is the one checked */
        }
        double a3[3][3] = {{gd[0], gd[1], gd[2]}, {gd[1], gd[3], gd[4]}, {gd[2], gd[4], gd[5]}};
        jacobi3(a3, e, NULL);
        double lo = fmin(e[0], fmin(e[1], e[2])), hi = fmax(e[0], fmax(e[1], e[2]));
        double big = fmax(fabs(lo), fabs(hi));
        /* within 1e-5 of a limit either verdict may come from rounding */
        if (fabs(lo) < 1e-5 * big || fabs(hi - FRAME_ANISO_MAX_COND * lo) < 1e-5 * hi) {
            near++;
            continue;
        }
        int want = lo > 1e-9 * big && hi <= FRAME_ANISO_MAX_COND * lo;
        char why[128] = "";
        int got = frame_aniso_check(g, why, sizeof why) == 0;
        want ? fine++ : bad++;
        if (got != want && wrong++ < 5)
            CHECK(0,
                  "matrix %d (eigenvalues %.6g %.6g %.6g, kappa %.6g): check says %s, expected %s",
                  it, e[0], e[1], e[2], hi / lo, got ? "fine" : why, want ? "fine" : "a refusal");
        if (!got && !want)
            CHECK(strstr(why, lo > 1e-9 * big ? "condition number" : "not positive definite") !=
                      NULL,
                  "matrix %d: message '%s'", it, why);
    }
    CHECK(wrong == 0, "%d of %d matrices got the wrong verdict", wrong, fine + bad);
    CHECK(fine > 50000 && bad > 50000, "too few of a kind: %d fine, %d refused (%d near a limit)",
          fine, bad, near);
    printf("frame check verdicts: %d fine, %d refused, %d near a limit left out, %d wrong\n", fine,
           bad, near, wrong);
}

int main(void)
{
    test_lattice();
    test_degenerate();
    test_neighbour_only();
    test_params();
    test_frame_checks();
    test_frame_check_verdicts();
    return test_finish("test_aniso");
}
