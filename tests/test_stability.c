/* test_stability.c: where the methods fail. Hard cases for a root finder on the blob field,
 * each rendered by every solver of the GL ray caster and compared pixel by pixel with the
 * exact CPU reference (cpuref.h), on small images (96^2, 97^2 for the exact-tangent case).
 *
 * Cases: grazing rays along a silhouette (camera zoomed onto the limb), a ray exactly tangent
 * to a blob, thin necks between two nodes about to separate (bounded and classic), the
 * saddle between three nodes just before and just after the hole opens, a camera inside the
 * surface, a camera inside a node's box but outside its ball, coincident nodes, nodes that
 * touch only at their support boundary, extreme radii (1e-4, 1e3, mixed 1e-2..1) and
 * thresholds near 0 and near the strength s.
 *
 * Solvers: Newton with 4, 8, 16 iterations, safe (8), each on the exact sum; the brute-force
 * pass (safe solver over every node at every pixel).
 *
 * Asserted, for every case:
 *  - the safe solver and the brute-force pass miss no pixel and add none beyond the
 *    pixels the reference marks ambiguous (rc_metrics.mismatch_unamb == 0);
 *  - no solver produces a NaN/Inf depth or normal on a hit pixel (nan_pixels == 0);
 *  - no solver reports a hit outside its segment: every hit point o + t d has t > 0 and lies
 *    in the union of the candidate balls (iso-balls rho_i for the bounded field, support balls
 *    R_i for the classic field), the only place a root can be, up to float rounding of the
 *    GL side: 1e-4 R_min + 4e-6 t (about 60 float32 ulps of t).
 * Newton's misses are measured and printed in the table (missed/extra unambiguous pixels),
 * never asserted: the poster's method is not exact and the table says where.
 * No GL context is a failure (a skip only with BLOBCAST_ALLOW_GL_SKIP=1).
 */
#include "check.h"
#include "rc_test_util.h"

#include "field.h"
#include "metrics.h"

#define NSOLVER 5
static const char *const solver_label[NSOLVER] = {"newton4", "newton8", "newton16", "safe",
                                                  "brute"};

typedef struct st_case {
    const char *name;
    rc_scene *s;
    rc_camera c;
} st_case;

/* A camera at eye looking at at, with a vertical fov, n x n pixels; clip planes from scale. */
static void look(rc_camera *c, double ex, double ey, double ez, double ax, double ay, double az,
                 double fov, int n, double scale)
{
    memset(c, 0, sizeof *c);
    c->eye[0] = ex, c->eye[1] = ey, c->eye[2] = ez;
    c->at[0] = ax, c->at[1] = ay, c->at[2] = az;
    c->up[1] = 1.0;
    if (fabs(ex - ax) < 1e-12 * scale && fabs(ez - az) < 1e-12 * scale)
        c->up[1] = 0.0, c->up[2] = 1.0; /* looking along y */
    c->fov_deg = fov;
    c->width = c->height = n;
    c->znear = 1e-4 * scale;
    c->zfar = 1e3 * scale;
}

static rc_scene *scene(rc_field field, float T)
{
    rc_scene *s = rc_scene_create();
    s->threshold = T;
    s->field = field;
    return s;
}

static void add(rc_scene *s, double x, double y, double z, double R, double str)
{
    rc_scene_add(s, (float)x, (float)y, (float)z, (float)R, (float)str, 0.0f);
}

/* Hit pixels whose hit point cannot be a root: t <= 0, not finite, or outside every
 * candidate ball by more than the float tolerance (see the header). */
static long outside_segments(const rc_scene *s, const rc_camera *c, const uint8_t *mask,
                             const float *depth, double *worst)
{
    double rmin = INFINITY;
    for (uint32_t i = 0; i < s->count; i++)
        rmin = fmin(rmin, s->nodes[i].r);
    long bad = 0;
    *worst = 0.0;
    for (int j = 0; j < c->height; j++)
        for (int i = 0; i < c->width; i++) {
            size_t p = (size_t)j * c->width + i;
            if (!mask[p])
                continue;
            double t = depth[p];
            if (!(t > 0.0) || !isfinite(t)) {
                bad++;
                continue;
            }
            double o[3], d[3];
            rc_camera_ray(c, i + 0.5, j + 0.5, o, d);
            double x[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
            double out = INFINITY;
            for (uint32_t k = 0; k < s->count; k++) {
                const rc_node *n = &s->nodes[k];
                double dx = x[0] - n->x, dy = x[1] - n->y, dz = x[2] - n->z;
                double dist = sqrt(dx * dx + dy * dy + dz * dz) - rc_node_ball_radius(s, n);
                out = fmin(out, dist);
            }
            double tol = 1e-4 * rmin + 4e-6 * t;
            if (out > tol) {
                bad++;
                *worst = fmax(*worst, out / rmin);
            }
        }
    return bad;
}

typedef struct st_row {
    uint64_t ref_hits, amb;
    long missed[NSOLVER], extra[NSOLVER], nan[NSOLVER], outside[NSOLVER];
    double depth_max[NSOLVER];
} st_row;

/* What a failing case needs for a bug report: the first few unambiguous mismatches. */
static void print_mismatches(const st_case *k, const rc_cpuref_image *ref, const uint8_t *mask,
                             const float *depth, const char *solver)
{
    int shown = 0;
    for (int j = 0; j < k->c.height && shown < 6; j++)
        for (int i = 0; i < k->c.width && shown < 6; i++) {
            size_t p = (size_t)j * k->c.width + i;
            if (ref->ambiguous[p] || (ref->mask[p] != 0) == (mask[p] != 0))
                continue;
            double o[3], d[3];
            rc_camera_ray(&k->c, i + 0.5, j + 0.5, o, d);
            rc_cpuref_hit h;
            rc_cpuref_opts ro = rc_cpuref_opts_default();
            rc_cpuref_ray(k->s, &ro, o, d, &h);
            fprintf(stderr,
                    "  %s %s: pixel (%d,%d) ray o (%.6g,%.6g,%.6g) d (%.6g,%.6g,%.6g): reference "
                    "hit %d t %.9g slope %.3g eye_inside %d; GL hit %d t %.9g\n",
                    k->name, solver, i, j, o[0], o[1], o[2], d[0], d[1], d[2], h.hit, h.t, h.slope,
                    h.eye_inside, mask[p] != 0, (double)depth[p]);
            shown++;
        }
}

static void run_case(rc_renderer *r, st_case *k, st_row *row)
{
    memset(row, 0, sizeof *row);
    rc_cpuref_image *ref = rc_cpuref_image_create();
    int rc = rc_cpuref_render(k->s, &k->c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", k->name, rc);
    row->ref_hits = ref->hits;
    row->amb = ref->ambiguous_count;
    size_t np = (size_t)k->c.width * k->c.height;
    for (int v = 0; v < NSOLVER; v++) {
        rc_opts o = rc_opts_default();
        o.sum = v == 4 ? RC_SUM_BRUTE : RC_SUM_EXACT;
        o.solver = v >= 3 ? RC_SOLVER_SAFE : RC_SOLVER_NEWTON;
        o.iters = v == 0 ? 4 : (v == 2 ? 16 : 8);
        float *depth, *normal;
        uint8_t *mask;
        rc_stats st;
        rc = rct_render_read(r, k->s, &k->c, &o, &st, &depth, &normal, &mask);
        CHECK(rc == 0, "%s %s: render expected 0, got %d", k->name, solver_label[v], rc);
        rc_metrics m;
        memset(&m, 0, sizeof m);
        if (rc == 0)
            rc = rc_metrics_compare(ref, mask, depth, normal, ref->r_min, &m);
        CHECK(rc == 0, "%s %s: metrics expected 0, got %d", k->name, solver_label[v], rc);
        long miss_u = 0, extra_u = 0;
        for (size_t p = 0; p < np; p++) {
            if (ref->ambiguous[p] || (ref->mask[p] != 0) == (mask[p] != 0))
                continue;
            if (ref->mask[p])
                miss_u++;
            else
                extra_u++;
        }
        double worst;
        long out = outside_segments(k->s, &k->c, mask, depth, &worst);
        row->missed[v] = miss_u;
        row->extra[v] = extra_u;
        row->nan[v] = (long)m.nan_pixels;
        row->outside[v] = out;
        row->depth_max[v] = m.depth_max_unamb;
        CHECK(m.nan_pixels == 0, "%s %s: expected no NaN/Inf hit pixels, got %llu", k->name,
              solver_label[v], (unsigned long long)m.nan_pixels);
        CHECK(out == 0,
              "%s %s: expected every hit inside its segment (a candidate ball), got %ld pixels "
              "outside (worst %.3g R_min beyond the ball)",
              k->name, solver_label[v], out, worst);
        if (v >= 3 && m.mismatch_unamb)
            print_mismatches(k, ref, mask, depth, solver_label[v]);
        if (v >= 3)
            CHECK(m.mismatch_unamb == 0,
                  "%s %s: expected no coverage mismatch beyond the %llu ambiguous pixels, got "
                  "%llu (%ld missed, %ld extra; ref hits %llu)",
                  k->name, solver_label[v], (unsigned long long)m.ambiguous,
                  (unsigned long long)m.mismatch_unamb, miss_u, extra_u,
                  (unsigned long long)ref->hits);
        free(depth);
        free(normal);
        free(mask);
    }
    rc_cpuref_image_destroy(ref);
}

/* ---- the cases ---- */

static int build_cases(st_case *cs)
{
    int n = 0;
    const double T = 0.3, rho = rc_iso_radius(1.0, 1.0, T);
    for (int f = 0; f < 2; f++) {
        rc_field fd = f ? RC_FIELD_CLASSIC : RC_FIELD_BOUNDED;
        const char *fs = f ? " (classic)" : "";
        /* the radius of the lone node's surface in this field */
        double r0 = f ? rc_iso_radius(1.0, 1.0, T) : rho;
        char *name;

        /* grazing: two blending nodes, camera zoomed onto the upper silhouette */
        st_case *k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, -0.4, 0, 0, 1, 1);
        add(k->s, 0.4, 0, 0, 1, 1);
        {
            rc_cpuref_hit h;
            rc_cpuref_opts ro = rc_cpuref_opts_default();
            double o[3] = {0, 3, 0}, d[3] = {0, -1, 0};
            rc_cpuref_ray(k->s, &ro, o, d, &h); /* the top of the blend at x = 0 */
            double top = 3 - h.t;
            look(&k->c, 0, top, 4, 0, top, 0, 1.0, 96, 1.0);
        }
        name = malloc(64);
        snprintf(name, 64, "grazing silhouette%s", fs);
        k->name = name;

        /* tangent: the centre pixel's ray (97^2, fov 4 deg) touches a lone node's surface */
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, 0, 0, 0, 1, 1);
        look(&k->c, r0, 0, 5, r0, 0, 0, 4.0, 97, 1.0);
        name = malloc(64);
        snprintf(name, 64, "tangent ray%s", fs);
        k->name = name;

        /* thin necks: the midpoint field reaches T at distance d0 (bounded: K(d0/2) = T,
         * classic: 2 K(d0/2) = T); nodes 0.1 % and 1 % closer than that */
        double half = f ? rc_iso_radius(1.0, 1.0, T / 2) : rho;
        for (int e = 0; e < 2; e++) {
            double eps = e ? 1e-2 : 1e-3;
            double h2 = half * (1 - eps);
            k = &cs[n++];
            k->s = scene(fd, (float)T);
            add(k->s, -h2, 0, 0, 1, 1);
            add(k->s, h2, 0, 0, 1, 1);
            look(&k->c, 0, 0, 3, 0, 0, 0, 6.0, 96, 1.0);
            name = malloc(64);
            snprintf(name, 64, "thin neck %g%s", eps, fs);
            k->name = name;
        }

        /* saddle: three nodes on a triangle of circumradius c; at the centroid all three K
         * are equal, so the hole through it opens at c = the lone iso radius (bounded) or
         * where 3 K(c) = T (classic); just closed and just open */
        double cr = f ? rc_iso_radius(1.0, 1.0, T / 3) : rho;
        for (int e = 0; e < 2; e++) {
            double c = cr * (e ? 1.001 : 0.999);
            k = &cs[n++];
            k->s = scene(fd, (float)T);
            for (int v = 0; v < 3; v++)
                add(k->s, c * cos(2 * M_PI * v / 3), c * sin(2 * M_PI * v / 3), 0, 1, 1);
            look(&k->c, 0.02, 0.01, 3, 0, 0, 0, 8.0, 96, 1.0);
            name = malloc(64);
            snprintf(name, 64, "saddle, hole %s%s", e ? "open" : "closed", fs);
            k->name = name;
        }

        /* camera inside the surface: at a node centre of a 20-node cluster */
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        rct_state = 4242;
        while (k->s->count < 20) {
            double x = rct_rand() * 2 - 1, y = rct_rand() * 2 - 1, z = rct_rand() * 2 - 1;
            if (x * x + y * y + z * z <= 1.0)
                add(k->s, x, y, z, 0.6, 1);
        }
        {
            const rc_node *a = &k->s->nodes[0];
            look(&k->c, a->x, a->y, a->z, 0, 0, 0, 70.0, 96, 1.0);
            if (hypot(a->x, hypot(a->y, a->z)) < 1e-3)
                k->c.at[0] = 1;
            double eye[3] = {a->x, a->y, a->z};
            double fe = rc_field_eval(k->s->nodes, k->s->count, fd, eye, NULL);
            CHECK(fe >= T, "camera inside%s: the eye should be inside (field %.3f >= T %.3f)", fs,
                  fe, T);
        }
        name = malloc(64);
        snprintf(name, 64, "camera inside the surface%s", fs);
        k->name = name;

        /* camera inside a node's box (corner region) but outside its ball and surface */
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, 0, 0, 0, 1, 1);
        add(k->s, 0.5, 0.1, 0, 1, 1);
        {
            double b = f ? 1.0 : rho; /* the ball the box encloses */
            double e = 0.8 * b;       /* |eye| = 1.39 b: outside the ball, inside the box */
            look(&k->c, e, e, e, 0.1, 0, 0, 90.0, 96, 1.0);
        }
        name = malloc(64);
        snprintf(name, 64, "camera in a box corner%s", fs);
        k->name = name;

        /* coincident nodes: a pair and a triple at the same centres, one node apart */
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, -0.5, 0, 0, 1, 1);
        add(k->s, -0.5, 0, 0, 1, 1);
        for (int v = 0; v < 3; v++)
            add(k->s, 0.5, 0.2, 0, 1, 1);
        add(k->s, 1.6, 0, 0, 1, 1);
        look(&k->c, 0.3, 0.5, 4, 0.3, 0, 0, 50.0, 96, 1.0);
        name = malloc(64);
        snprintf(name, 64, "coincident nodes%s", fs);
        k->name = name;

        /* supports touching at one point: centres 2 R apart */
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, -1, 0, 0, 1, 1);
        add(k->s, 1, 0, 0, 1, 1);
        look(&k->c, 0, 0.3, 2.5, 0, 0, 0, 45.0, 96, 1.0);
        name = malloc(64);
        snprintf(name, 64, "supports touching%s", fs);
        k->name = name;

        /* extreme radii: a 3-node blend at R = 1e-4 and at R = 1e3, and radii 1e-2 .. 1 */
        static const double scales[2] = {1e-4, 1e3};
        for (int e = 0; e < 2; e++) {
            double R = scales[e];
            k = &cs[n++];
            k->s = scene(fd, (float)T);
            add(k->s, -0.3 * R, 0, 0, R, 1);
            add(k->s, 0.3 * R, 0.1 * R, 0, R, 1);
            add(k->s, 0, 0.45 * R, 0.2 * R, R, 1);
            look(&k->c, 0.4 * R, 0.6 * R, 3.5 * R, 0, 0.1 * R, 0, 40.0, 96, R);
            name = malloc(64);
            snprintf(name, 64, "radius %g%s", R, fs);
            k->name = name;
        }
        k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, 0, 0, 0, 1, 1);
        add(k->s, 0.75, 0, 0, 0.3, 1);
        add(k->s, 0.9, 0.05, 0, 0.05, 1);
        add(k->s, 0.93, 0.0, 0.02, 0.01, 1);
        look(&k->c, 0.6, 0.1, 1.6, 0.6, 0, 0, 45.0, 96, 1.0);
        name = malloc(64);
        snprintf(name, 64, "radii 1e-2..1%s", fs);
        k->name = name;

        /* thresholds near 0 (a blend of three) and near the strength s = 1: iso-balls of
         * radius 0.022 R; a neighbour 0.99 R away barely reaches node 0's ball and shrinks it
         * (bounded) or grows it (classic) by a hair; the camera is close */
        k = &cs[n++];
        k->s = scene(fd, 1e-3f);
        add(k->s, -0.3, 0, 0, 1, 1);
        add(k->s, 0.3, 0.1, 0, 1, 1);
        add(k->s, 0, 0.4, 0.2, 1, 1);
        look(&k->c, 0.1, 0.1, 5, 0, 0.1, 0, 45.0, 96, 1.0);
        name = malloc(64);
        snprintf(name, 64, "threshold 0.001%s", fs);
        k->name = name;
        k = &cs[n++];
        k->s = scene(fd, 0.999f);
        add(k->s, 0, 0, 0, 1, 1);
        add(k->s, 0.99, 0, 0, 1, 1);
        add(k->s, -1.5, 0.3, 0, 1, 1);
        look(&k->c, 0.01, 0.02, 0.12, 0, 0, 0, 25.0, 96, 0.05);
        name = malloc(64);
        snprintf(name, 64, "threshold 0.999%s", fs);
        k->name = name;
    }
    return n;
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_stability");
    st_case cases[64];
    int n = build_cases(cases);
    printf("| case | ref hits | ambiguous |");
    for (int v = 0; v < NSOLVER; v++)
        printf(" %s |", solver_label[v]);
    printf(" safe depth max (R) |\n|---|---|---|");
    for (int v = 0; v < NSOLVER; v++)
        printf("---|");
    printf("---|\n");
    long newton_total[3] = {0, 0, 0};
    for (int i = 0; i < n; i++) {
        st_row row;
        run_case(r, &cases[i], &row);
        printf("| %s | %llu | %llu |", cases[i].name, (unsigned long long)row.ref_hits,
               (unsigned long long)row.amb);
        for (int v = 0; v < NSOLVER; v++) {
            printf(" %ld/%ld", row.missed[v], row.extra[v]);
            if (row.nan[v] || row.outside[v])
                printf(" (nan %ld, outside %ld)", row.nan[v], row.outside[v]);
            printf(" |");
            if (v < 3)
                newton_total[v] += row.missed[v] + row.extra[v];
        }
        printf(" %.2e |\n", row.depth_max[3]);
        fflush(stdout);
    }
    printf("\ncells: missed/extra pixels outside the reference's ambiguous set; images 96^2 "
           "(97^2 tangent).\nNewton mismatched pixels over all cases: 4 iters %ld, 8 iters %ld, "
           "16 iters %ld\n",
           newton_total[0], newton_total[1], newton_total[2]);
    for (int i = 0; i < n; i++) {
        rc_scene_destroy(cases[i].s);
        free((char *)cases[i].name);
    }
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_stability");
}
