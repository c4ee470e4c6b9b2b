/* test_rc_stability.c: where the methods fail. Hard cases for a root finder on the blob field,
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
 * Two larger bounded scenes (the poster's 100-node cluster, a 150-node lattice block) make the
 * approximate sums differ from the exact one.
 *
 * Methods: Newton with 4, 8, 16 iterations, safe (8), each on the exact sum; the brute-force
 * pass (safe solver over every node at every pixel); k nearest + ambient grid, and the ambient
 * grid alone, both with the safe solver.
 *
 * Asserted, for every case:
 *  - the safe solver and the brute-force pass miss no pixel and add none beyond the
 *    pixels the reference marks ambiguous (core_metrics.mismatch_unamb == 0);
 *  - no solver produces a NaN/Inf depth or normal on a hit pixel (nan_pixels == 0);
 *  - no solver reports a hit outside its segment: every hit point o + t d has t > 0 and lies
 *    in the union of the candidate balls (iso-balls rho_i for the bounded field, support balls
 *    R_i for the classic field), the only place a root can be, up to float rounding of the
 *    GL side: 1e-4 R_min + 4e-6 t (about 60 float32 ulps of t).
 *  - every method's error stays within its bound for the case (stability_bounds.h: missed +
 *    extra unambiguous pixels, depth RMS, mean normal error; margins below), so that a
 *    regression of Newton, knn or the ambient grid fails, not only one of the exact methods;
 *  - the exact methods' largest depth error is <= EXACT_DEPTH_MAX.
 * No GL context is a failure (a skip only with BLOBCAST_ALLOW_GL_SKIP=1).
 */
#include "check.h"
#include "rc_test_util.h"

#include "field.h"
#include "metrics.h"

#define STR_(x) #x
#define XSTR(x) STR_(x)

/* The methods measured on every case: the poster's Newton at 4, 8 and 16 iterations and the
 * safe solver on the exact sum, the brute-force pass, and the two approximate sums (k nearest
 * plus the ambient grid, the ambient grid alone; defaults k 16, grid 64^3) with the safe
 * solver, so that their error is the sum's own. */
typedef struct st_method {
    const char *label;
    rc_sum sum;
    rc_solver solver;
    int iters;
    int exact; /* asserted exact: no unambiguous mismatch, depth and normal at rounding level */
} st_method;
static const st_method methods[] = {
    {"newton4", RC_SUM_EXACT, RC_SOLVER_NEWTON, 4, 0},
    {"newton8", RC_SUM_EXACT, RC_SOLVER_NEWTON, 8, 0},
    {"newton16", RC_SUM_EXACT, RC_SOLVER_NEWTON, 16, 0},
    {"safe", RC_SUM_EXACT, RC_SOLVER_SAFE, 8, 1},
    {"brute", RC_SUM_BRUTE, RC_SOLVER_SAFE, 8, 1},
    {"knn", RC_SUM_KNN, RC_SOLVER_SAFE, 8, 0},
    {"ambient", RC_SUM_AMBIENT, RC_SOLVER_SAFE, 8, 0},
};
#define NSOLVER ((int)(sizeof methods / sizeof methods[0]))

/* Every method's error on every case is bounded a little above what it achieves: the table
 * in stability_bounds.h, written by this test (BLOBCAST_STABILITY_OUT=DIR writes
 * DIR/stability_bounds.h with the margins below applied to the errors just measured, and
 * DIR/stability-table.md, the table docs/testing.md shows). Margins: mismatched pixels
 * 1.2x + 2 (0 for the exact methods), kept below the case's hits so that a method missing
 * every pixel fails (unless it already does: then the bound is what it achieves); the pixels
 * both hit, over which the depth and normal errors run, at least 1/1.2 of those achieved,
 * less 2, so that statistics over a handful of pixels cannot pass for the whole image; depth
 * RMS and mean normal error 1.5x, rounded up to two
 * digits, never below 2e-6 R and 1e-3 deg (a few float32 roundings of the GL side: the safe
 * solver refines to 1e-6 R and achieves 2e-7..5e-7 R RMS, 1e-5..1e-4 deg mean on most cases).
 * So an error that doubles fails, unless it stays under those floors or is a pixel count of
 * at most 2. On top, the exact methods (safe, brute) miss and add no unambiguous pixel and
 * their largest depth error stays under EXACT_DEPTH_MAX (achieved: 4.2e-4 R on the 1e-2..1
 * radii case, measured in units of its 0.01 node, <= 3.4e-5 R elsewhere). */
#define MARGIN_PX_MUL 1.2
#define MARGIN_PX_ADD 2
#define MARGIN_ERR_MUL 1.5
#define FLOOR_DEPTH 2e-6
#define FLOOR_NORMAL 1e-3
#define EXACT_DEPTH_MAX 1e-3

typedef struct st_bound {
    const char *case_name, *method;
    long mismatch;      /* unambiguous mismatched pixels */
    long compared_min;  /* at least this many unambiguous pixels hit by both (the depth and
                         * normal statistics run over them) */
    double depth_rms;   /* over pixels both hit, ambiguous ones excluded, units of R_min */
    double normal_mean; /* degrees, ambiguous pixels excluded */
} st_bound;

static const st_bound bounds[] = {
#include "stability_bounds.h"
};

typedef struct st_case {
    const char *name;
    core_nodeset *s;
    core_camera c;
} st_case;

/* A camera at eye looking at at, with a vertical fov, n x n pixels; clip planes from scale. */
static void look(core_camera *c, double ex, double ey, double ez, double ax, double ay, double az,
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

static core_nodeset *scene(core_field field, float T)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = T;
    s->field = field;
    return s;
}

static void add(core_nodeset *s, double x, double y, double z, double R, double str)
{
    core_nodeset_add(s, (float)x, (float)y, (float)z, (float)R, (float)str, 0.0f);
}

/* Hit pixels whose hit point cannot be a root: t <= 0, not finite, or outside every
 * candidate ball by more than the float tolerance (see the header). */
static long outside_segments(const core_nodeset *s, const core_camera *c, const uint8_t *mask,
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
            core_camera_ray(c, i + 0.5, j + 0.5, o, d);
            double x[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
            double out = INFINITY;
            for (uint32_t k = 0; k < s->count; k++) {
                const core_node *n = &s->nodes[k];
                double dx = x[0] - n->x, dy = x[1] - n->y, dz = x[2] - n->z;
                double dist = sqrt(dx * dx + dy * dy + dz * dz) - core_node_ball_radius(s, n);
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
    long missed[NSOLVER], extra[NSOLVER], compared[NSOLVER];
    double depth_rms[NSOLVER], depth_max[NSOLVER], normal_mean[NSOLVER];
} st_row;

static const st_bound *find_bound(const char *case_name, const char *method)
{
    for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++)
        if (!strcmp(bounds[i].case_name, case_name) && !strcmp(bounds[i].method, method))
            return &bounds[i];
    return NULL;
}

/* What a failing case needs for a bug report: the first few unambiguous mismatches. */
static void print_mismatches(const st_case *k, const core_cpuref_image *ref, const uint8_t *mask,
                             const float *depth, const char *solver)
{
    int shown = 0;
    for (int j = 0; j < k->c.height && shown < 6; j++)
        for (int i = 0; i < k->c.width && shown < 6; i++) {
            size_t p = (size_t)j * k->c.width + i;
            if (ref->ambiguous[p] || (ref->mask[p] != 0) == (mask[p] != 0))
                continue;
            double o[3], d[3];
            core_camera_ray(&k->c, i + 0.5, j + 0.5, o, d);
            core_cpuref_hit h;
            core_cpuref_opts ro = core_cpuref_opts_default();
            core_cpuref_ray(k->s, &ro, o, d, &h);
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
    core_cpuref_image *ref = core_cpuref_image_create();
    int rc = core_cpuref_render(k->s, &k->c, NULL, ref);
    CHECK(rc == 0, "%s: cpuref expected 0, got %d", k->name, rc);
    row->ref_hits = ref->hits;
    row->amb = ref->ambiguous_count;
    for (int v = 0; v < NSOLVER; v++) {
        const st_method *me = &methods[v];
        rc_opts o = rc_opts_default();
        o.sum = me->sum;
        o.solver = me->solver;
        o.iters = me->iters;
        float *depth, *normal;
        uint8_t *mask;
        rc_stats st;
        rc = rct_render_read(r, k->s, &k->c, &o, &st, &depth, &normal, &mask);
        CHECK(rc == 0, "%s %s: render expected 0, got %d", k->name, me->label, rc);
        core_metrics m;
        memset(&m, 0, sizeof m);
        if (rc == 0)
            rc = core_metrics_compare(ref, mask, depth, normal, ref->r_min, &m);
        CHECK(rc == 0, "%s %s: metrics expected 0, got %d", k->name, me->label, rc);
        long miss_u = 0, extra_u = 0, both_u = 0;
        for (size_t p = 0; p < m.pixels; p++) {
            both_u += !ref->ambiguous[p] && ref->mask[p] && mask[p];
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
        row->compared[v] = both_u;
        row->depth_rms[v] = m.depth_rms_unamb;
        row->depth_max[v] = m.depth_max_unamb;
        row->normal_mean[v] = m.normal_mean_unamb_deg;
        CHECK(m.nan_pixels == 0, "%s %s: expected no NaN/Inf hit pixels, got %llu", k->name,
              me->label, (unsigned long long)m.nan_pixels);
        CHECK(out == 0,
              "%s %s: expected every hit inside its segment (a candidate ball), got %ld pixels "
              "outside (worst %.3g R_min beyond the ball)",
              k->name, me->label, out, worst);
        if (me->exact) {
            if (m.mismatch_unamb)
                print_mismatches(k, ref, mask, depth, me->label);
            CHECK(m.mismatch_unamb == 0,
                  "%s %s: expected no coverage mismatch beyond the %llu ambiguous pixels, got "
                  "%llu (%ld missed, %ld extra; ref hits %llu)",
                  k->name, me->label, (unsigned long long)m.ambiguous,
                  (unsigned long long)m.mismatch_unamb, miss_u, extra_u,
                  (unsigned long long)ref->hits);
            CHECK(m.depth_max_unamb <= EXACT_DEPTH_MAX,
                  "%s %s: max depth error expected <= %g R, got %.3g R", k->name, me->label,
                  EXACT_DEPTH_MAX, m.depth_max_unamb);
        }
        {
            const st_bound *b = find_bound(k->name, me->label);
            CHECK(b != NULL,
                  "%s %s: no bound in stability_bounds.h (regenerate it: see the file's "
                  "header)",
                  k->name, me->label);
            if (b) {
                CHECK(miss_u + extra_u <= b->mismatch,
                      "%s %s: unambiguous mismatched pixels expected <= %ld, got %ld (%ld "
                      "missed, %ld extra)",
                      k->name, me->label, b->mismatch, miss_u + extra_u, miss_u, extra_u);
                CHECK(both_u >= b->compared_min,
                      "%s %s: expected >= %ld unambiguous pixels hit by both (the depth and "
                      "normal errors run over them), got %ld",
                      k->name, me->label, b->compared_min, both_u);
                CHECK(m.depth_rms_unamb <= b->depth_rms,
                      "%s %s: depth RMS expected <= %.3g R, got %.3g R", k->name, me->label,
                      b->depth_rms, m.depth_rms_unamb);
                CHECK(m.normal_mean_unamb_deg <= b->normal_mean,
                      "%s %s: mean normal error expected <= %.3g deg, got %.3g deg", k->name,
                      me->label, b->normal_mean, m.normal_mean_unamb_deg);
            }
        }
        free(depth);
        free(normal);
        free(mask);
    }
    core_cpuref_image_destroy(ref);
}

/* ---- the cases ---- */

static int build_cases(st_case *cs)
{
    int n = 0;
    const double T = 0.3, rho = core_iso_radius(1.0, 1.0, T);
    for (int f = 0; f < 2; f++) {
        core_field fd = f ? CORE_FIELD_CLASSIC : CORE_FIELD_BOUNDED;
        const char *fs = f ? " (classic)" : "";
        /* the radius of the lone node's surface in this field */
        double r0 = f ? core_iso_radius(1.0, 1.0, T) : rho;
        char *name;

        /* grazing: two blending nodes, camera zoomed onto the upper silhouette */
        st_case *k = &cs[n++];
        k->s = scene(fd, (float)T);
        add(k->s, -0.4, 0, 0, 1, 1);
        add(k->s, 0.4, 0, 0, 1, 1);
        {
            core_cpuref_hit h;
            core_cpuref_opts ro = core_cpuref_opts_default();
            double o[3] = {0, 3, 0}, d[3] = {0, -1, 0};
            core_cpuref_ray(k->s, &ro, o, d, &h); /* the top of the blend at x = 0 */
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
        double half = f ? core_iso_radius(1.0, 1.0, T / 2) : rho;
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
        double cr = f ? core_iso_radius(1.0, 1.0, T / 3) : rho;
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
            const core_node *a = &k->s->nodes[0];
            look(&k->c, a->x, a->y, a->z, 0, 0, 0, 70.0, 96, 1.0);
            if (hypot(a->x, hypot(a->y, a->z)) < 1e-3)
                k->c.at[0] = 1;
            double eye[3] = {a->x, a->y, a->z};
            double fe = core_field_eval(k->s->nodes, k->s->count, fd, eye, NULL);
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
    /* Scenes large enough that k nearest (16) is not every node, so that knn's and the
     * ambient grid's approximation shows: the poster's 100-node cluster and a 150-node
     * jittered lattice block (rc_test_util.h), bounded field. */
    st_case *k = &cs[n++];
    k->s = core_nodeset_create();
    rct_poster(k->s, 100, 12345);
    rct_camera(&k->c, k->s, 96, 96);
    k->name = strdup("poster cluster 100");
    k = &cs[n++];
    k->s = core_nodeset_create();
    rct_block(k->s, 6, 5, 5, 0.05, 99);
    rct_camera(&k->c, k->s, 96, 96);
    k->name = strdup("lattice block 150");
    return n;
}

/* x * mul rounded up to two significant digits, at least lo. */
static double bound_up(double x, double mul, double lo)
{
    double v = x * mul;
    if (!(v > lo))
        return lo;
    double e = pow(10.0, floor(log10(v)) - 1);
    return ceil(v / e - 1e-9) * e;
}

/* BLOBCAST_STABILITY_OUT=DIR: the errors just measured as the markdown table of
 * docs/testing.md (each cell: achieved, then the bound asserted) and as a fresh
 * stability_bounds.h with the margins applied, to review and commit when a change of the
 * ray caster moves an error honestly. */
static void write_outputs(const char *dir, const st_case *cs, const st_row *rows, int n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/stability_bounds.h", dir);
    FILE *h = fopen(path, "w");
    snprintf(path, sizeof path, "%s/stability-table.md", dir);
    FILE *md = fopen(path, "w");
    CHECK(h && md, "BLOBCAST_STABILITY_OUT: cannot write into %s", dir);
    if (!h || !md) {
        if (h)
            fclose(h);
        if (md)
            fclose(md);
        return;
    }
    fprintf(
        h,
        "/* stability_bounds.h: the per-case, per-method error bounds that test_rc_stability.c\n"
        " * asserts for every method. Written by `BLOBCAST_STABILITY_OUT=DIR test_rc_stability`\n"
        " * from the errors it measured, with test_rc_stability.c's margins applied (pixels\n"
        " * %.1fx + %d, 0 for safe and brute, below the case's hits unless every one is\n"
        " * missed already; pixels compared at least 1/%.1f of those achieved, less %d; depth\n"
        " * RMS and mean normal error %.1fx, floors %g R and %g deg); reviewed, then\n"
        " * committed. Fields: case, method, unambiguous mismatched pixels, unambiguous pixels\n"
        " * hit by both (at least), depth RMS (units of R_min), mean normal error (deg). */\n"
        "/* clang-format off */\n",
        MARGIN_PX_MUL, MARGIN_PX_ADD, MARGIN_PX_MUL, MARGIN_PX_ADD, MARGIN_ERR_MUL, FLOOR_DEPTH,
        FLOOR_NORMAL);
    for (int i = 0; i < n; i++)
        for (int v = 0; v < NSOLVER; v++) {
            long px = rows[i].missed[v] + rows[i].extra[v];
            long pxb = methods[v].exact ? 0 : (long)floor(px * MARGIN_PX_MUL) + MARGIN_PX_ADD;
            /* below the case's hits, so that missing every pixel fails, unless the method
             * already does (then exactly what it achieves) */
            long hits = (long)rows[i].ref_hits;
            if (pxb >= hits)
                pxb = px >= hits ? px : hits - 1;
            long cmp = rows[i].compared[v];
            long cmin = (long)floor(cmp / MARGIN_PX_MUL) - MARGIN_PX_ADD;
            fprintf(h, "{\"%s\", \"%s\", %ld, %ld, %.2g, %.2g},\n", cs[i].name, methods[v].label,
                    pxb, cmin > 0 ? cmin : 0,
                    bound_up(rows[i].depth_rms[v], MARGIN_ERR_MUL, FLOOR_DEPTH),
                    bound_up(rows[i].normal_mean[v], MARGIN_ERR_MUL, FLOOR_NORMAL));
        }
    static const char *const what[3] = {"Unambiguous mismatched pixels (missed + extra)",
                                        "Depth RMS, units of the smallest R",
                                        "Mean normal error, degrees"};
    fprintf(md, "<!-- written by BLOBCAST_STABILITY_OUT=DIR build/bin/test_rc_stability; do not edit "
                "by hand -->\n");
    for (int t = 0; t < 3; t++) {
        fprintf(md, "\n%s. Each cell: measured (bound asserted).%s\n\n| case | ref hits |", what[t],
                t == 1 ? " Safe and brute: also max depth error <= " XSTR(EXACT_DEPTH_MAX) " R."
                       : "");
        for (int v = 0; v < NSOLVER; v++)
            fprintf(md, " %s |", methods[v].label);
        fprintf(md, "\n|---|---|");
        for (int v = 0; v < NSOLVER; v++)
            fprintf(md, "---|");
        fprintf(md, "\n");
        for (int i = 0; i < n; i++) {
            fprintf(md, "| %s | %llu |", cs[i].name, (unsigned long long)rows[i].ref_hits);
            for (int v = 0; v < NSOLVER; v++) {
                const st_bound *b = find_bound(cs[i].name, methods[v].label);
                if (t == 0) {
                    fprintf(md, " %ld", rows[i].missed[v] + rows[i].extra[v]);
                    if (b)
                        fprintf(md, " (%ld)", b->mismatch);
                } else {
                    double x = t == 1 ? rows[i].depth_rms[v] : rows[i].normal_mean[v];
                    fprintf(md, " %.2g", x);
                    if (b)
                        fprintf(md, " (%.2g)", t == 1 ? b->depth_rms : b->normal_mean);
                }
                fprintf(md, " |");
            }
            fprintf(md, "\n");
        }
    }
    fclose(h);
    fclose(md);
    printf("wrote %s/stability_bounds.h and %s/stability-table.md\n", dir, dir);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 64, 64);
    if (!r)
        return test_finish("test_rc_stability");
    st_case cases[64];
    st_row rows[64];
    int n = build_cases(cases);
    printf("| case | ref hits | ambiguous |");
    for (int v = 0; v < NSOLVER; v++)
        printf(" %s |", methods[v].label);
    printf(" safe depth max (R) |\n|---|---|---|");
    for (int v = 0; v < NSOLVER; v++)
        printf("---|");
    printf("---|\n");
    for (int i = 0; i < n; i++) {
        st_row *row = &rows[i];
        run_case(r, &cases[i], row);
        printf("| %s | %llu | %llu |", cases[i].name, (unsigned long long)row->ref_hits,
               (unsigned long long)row->amb);
        for (int v = 0; v < NSOLVER; v++)
            printf(" %ld/%ld %.2g %.2g |", row->missed[v], row->extra[v], row->depth_rms[v],
                   row->normal_mean[v]);
        printf(" %.2e |\n", row->depth_max[3]);
        fflush(stdout);
    }
    printf("\ncells: missed/extra pixels outside the reference's ambiguous set, depth RMS (R_min), "
           "mean normal error (deg); images 96^2 (97^2 tangent).\n");
    const char *out = getenv("BLOBCAST_STABILITY_OUT");
    if (out && *out)
        write_outputs(out, cases, rows, n);
    for (int i = 0; i < n; i++) {
        core_nodeset_destroy(cases[i].s);
        free((char *)cases[i].name);
    }
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_stability");
}
