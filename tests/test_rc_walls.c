/* test_rc_walls.c: the surface drawn stays inside the tank (docs/raycast-aniso.md, "The
 * tank's walls").
 *
 * The scene is a small simulator-like frame: a 6 x 6 x 6 lattice of water (spacing s = 1 cm,
 * jittered by 0.05 s) resting on the floor of a tank 6 x 10 x 6 s, R = 2 s, T = 0.4, with the
 * kernels of aniso_compute over the water and two layers of wall particles beyond the floor
 * and the four side walls, as the simulator computes them at publish time. Its field reaches
 * beyond the walls (measured here along the walls' normals: the precondition that the scene
 * shows the issue). With the clip box set to the tank (core_nodeset_set_clip) the surface
 * drawn must not: on every view (from below the floor, from two sides, from above a corner,
 * and from inside the tank's air looking down at a wall), for spheres and kernels, every hit
 * of the CPU reference lies inside the box within 1e-9 R, and every hit of the GL ray caster
 * (tiles, linked lists, boxes, the brute-force pass) within 2e-5 R, and GL agrees with the
 * reference to the exactness limits (depth RMS <= 1e-5 R, unambiguous coverage mismatch
 * <= 0.01 %, mean normal error <= 0.01 degrees: a wall's hit has the wall's normal). */
#include "check.h"
#include "rc_test_util.h"

#include "aniso.h"
#include "field.h"
#include "metrics.h"

#define S 0.01
#define NX 6
#define NY 6
#define NZ 6
#define TANK_Y 10

static const float tank_lo[3] = {0.0f, 0.0f, 0.0f};
static const float tank_hi[3] = {NX * S, TANK_Y *S, NZ *S};

/* The water and, when aniso, its kernels with the wall particles as neighbours. */
static void make_scene(core_nodeset *s, int aniso)
{
    uint64_t st = 77;
    core_nodeset_clear(s);
    s->threshold = 0.4f;
    s->field = CORE_FIELD_BOUNDED;
    float *pos = NULL;
    size_t n = 0, cap = 0;
    for (int pass = 0; pass < 2; pass++) /* 0: water, 1: walls (beyond the floor and sides) */
        for (int k = -2; k < NZ + 2; k++)
            for (int j = -2; j < TANK_Y; j++)
                for (int i = -2; i < NX + 2; i++) {
                    int water = i >= 0 && i < NX && j >= 0 && j < NY && k >= 0 && k < NZ;
                    int wall = i < 0 || i >= NX || j < 0 || k < 0 || k >= NZ;
                    if (pass == 0 ? !water : !wall)
                        continue;
                    double jit = pass == 0 ? 0.05 * S : 0.0;
                    float p[3] = {(float)((i + 0.5) * S + jit * (check_urand(&st) - 0.5)),
                                  (float)((j + 0.5) * S + jit * (check_urand(&st) - 0.5)),
                                  (float)((k + 0.5) * S + jit * (check_urand(&st) - 0.5))};
                    if (n == cap) {
                        cap = cap ? 2 * cap : 1024;
                        pos = xrealloc_array(pos, cap, 3 * sizeof *pos);
                    }
                    memcpy(pos + 3 * n++, p, sizeof p);
                    if (pass == 0)
                        core_nodeset_add(s, p[0], p[1], p[2], (float)(2 * S), 1.0f, 0.0f);
                }
    if (aniso) {
        aniso_params ap;
        aniso_params_default(&ap);
        ap.threads = 1;
        float *g = xmalloc_array(s->count, 6 * sizeof *g);
        aniso_stats ast;
        int rc = aniso_compute(&ap, pos, 3, s->count, (uint32_t)n, (float)(2 * S), NULL, NULL, 0.0f,
                               g, NULL, &ast);
        CHECK(rc == 0, "aniso_compute: expected 0, got %d", rc);
        core_nodeset_set_aniso(s, g);
        free(g);
    }
    free(pos);
    core_nodeset_update_bounds(s);
}

/* The field's largest reach beyond the floor and the four side walls, along their normals
 * (marched from outside in steps of R/128, a grid of R/4 over each face). */
static double field_reach(const core_nodeset *s)
{
    core_grid *g = core_grid_create_scene(s, 0.0);
    double R = 2 * S, best = 0.0;
    for (int face = 0; face < 6; face++) {
        if (face == 3)
            continue; /* the lid: nothing reaches it */
        int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
        for (double u = 0; u <= tank_hi[b]; u += 0.25 * R)
            for (double v = 0; v <= tank_hi[c]; v += 0.25 * R)
                for (double d = 2 * R; d > best; d -= R / 128) {
                    double x[3];
                    x[a] = face % 2 ? tank_hi[a] + d : tank_lo[a] - d;
                    x[b] = u;
                    x[c] = v;
                    if (core_grid_eval(g, s->field, x, NULL) >= s->threshold) {
                        best = d;
                        break;
                    }
                }
    }
    core_grid_destroy(g);
    return best;
}

/* How far the hit at t along the pixel's ray lies outside the tank (0 inside). */
static double outside(const core_camera *c, int i, int j, double t)
{
    double o[3], d[3], e = 0.0;
    core_camera_ray(c, i + 0.5, j + 0.5, o, d);
    for (int k = 0; k < 3; k++) {
        double x = o[k] + t * d[k];
        e = fmax(e, fmax(tank_lo[k] - x, x - tank_hi[k]));
    }
    return e;
}

static void view(core_camera *c, double ex, double ey, double ez, double ax, double ay, double az,
                 int up_z)
{
    memset(c, 0, sizeof *c);
    c->width = 96;
    c->height = 72;
    c->fov_deg = 50;
    c->eye[0] = ex, c->eye[1] = ey, c->eye[2] = ez;
    c->at[0] = ax, c->at[1] = ay, c->at[2] = az;
    c->up[up_z ? 2 : 1] = 1;
    c->znear = 1e-3;
    c->zfar = 10;
}

/* expect_hits: the view must see the water (0: must see nothing). */
static void check_view(rc_renderer *r, core_nodeset *s, const core_camera *c, const char *name,
                       int expect_hits)
{
    double R = 2 * S;
    core_cpuref_image *ref = core_cpuref_image_create();
    CHECK(core_cpuref_render(s, c, NULL, ref) == 0, "%s: reference render", name);
    double ref_out = 0.0;
    for (int j = 0; j < c->height; j++)
        for (int i = 0; i < c->width; i++) {
            size_t p = (size_t)j * c->width + i;
            if (ref->mask[p])
                ref_out = fmax(ref_out, outside(c, i, j, ref->depth[p]));
        }
    printf("%s: reference %llu hits, farthest outside the tank %.3g R\n", name,
           (unsigned long long)ref->hits, ref_out / R);
    CHECK(expect_hits ? ref->hits > 0 : ref->hits == 0,
          "%s: the reference should see %s (%llu hits)", name,
          expect_hits ? "the water" : "nothing", (unsigned long long)ref->hits);
    CHECK(ref_out <= 1e-9 * R, "%s: reference hits outside the tank by up to %.3g R (%.3f mm)",
          name, ref_out / R, 1e3 * ref_out);
    static const struct {
        int path, brute;
        const char *name;
    } modes[] = {{RC_PATH_TILES, 0, "tiles"},
                 {RC_PATH_LINKED, 0, "linked lists"},
                 {RC_PATH_BOXES, 0, "boxes"},
                 {RC_PATH_BOXES, 1, "brute force"}};
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        rc_opts o = rc_opts_default();
        o.pixel_lists = modes[m].path;
        if (modes[m].brute)
            o.sum = RC_SUM_BRUTE;
        float *depth, *normal;
        uint8_t *mask;
        rc_stats st;
        int rc = rct_render_read(r, s, c, &o, &st, &depth, &normal, &mask);
        CHECK(rc == 0, "%s, %s: render (%s)", name, modes[m].name, rc_renderer_error(r));
        double gl_out = 0.0;
        size_t gl_hits = 0, bad = 0;
        for (int j = 0; j < c->height; j++)
            for (int i = 0; i < c->width; i++) {
                size_t p = (size_t)j * c->width + i;
                bad += !isfinite(depth[p]) || !isfinite(normal[3 * p]);
                if (mask[p])
                    gl_out = fmax(gl_out, outside(c, i, j, depth[p])), gl_hits++;
            }
        CHECK(bad == 0, "%s, %s: %zu pixels with a depth or normal not finite", name, modes[m].name,
              bad);
        CHECK(expect_hits || gl_hits == 0, "%s, %s: %zu hits where the reference sees nothing",
              name, modes[m].name, gl_hits);
        core_metrics mt;
        core_metrics_compare(ref, mask, depth, normal, R, &mt);
        char line[256];
        core_metrics_format(&mt, line, sizeof line);
        printf("%s, %s: farthest outside %.3g R; %s\n", name, modes[m].name, gl_out / R, line);
        CHECK(gl_out <= 2e-5 * R, "%s, %s: hits outside the tank by up to %.3g R (%.3f mm)", name,
              modes[m].name, gl_out / R, 1e3 * gl_out);
        CHECK(mt.mismatch_unamb_pct <= 0.01, "%s, %s: unambiguous mismatch %.4f %% (limit 0.01)",
              name, modes[m].name, mt.mismatch_unamb_pct);
        CHECK(mt.depth_rms_unamb <= 1e-5, "%s, %s: depth RMS %.3g R (limit 1e-5)", name,
              modes[m].name, mt.depth_rms_unamb);
        CHECK(mt.normal_mean_unamb_deg <= 0.01, "%s, %s: normals %.4f deg mean (limit 0.01)", name,
              modes[m].name, mt.normal_mean_unamb_deg);
        free(depth), free(normal), free(mask);
    }
    core_cpuref_image_destroy(ref);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, 96, 72);
    if (!r)
        return test_finish("test_rc_walls");
    core_nodeset *s = core_nodeset_create();
    for (int aniso = 0; aniso <= 1; aniso++) {
        make_scene(s, aniso);
        const char *kind = aniso ? "kernels" : "spheres";
        double reach = field_reach(s);
        printf("%s: %u nodes, the field reaches %.3f s (%.2f mm) beyond the walls\n", kind,
               s->count, reach / S, 1e3 * reach);
        CHECK(reach > 0.3 * S, "%s: the scene's field should reach beyond the walls (got %.3f s)",
              kind, reach / S);
        core_nodeset_set_clip(s, tank_lo, tank_hi);
        core_camera c;
        char name[96];
        static const double views[5][7] = {
            {0.031, -0.15, 0.029, 0.03, 0.03, 0.03, 1}, /* from below, through the floor */
            {-0.15, 0.04, 0.028, 0.03, 0.03, 0.03, 0},  /* the x- wall, level */
            {0.032, 0.07, 0.2, 0.03, 0.02, 0.03, 0},    /* the z+ wall, a little above */
            {0.17, 0.16, 0.21, 0.03, 0.02, 0.03, 0},    /* above a corner */
            {0.05, 0.095, 0.05, 0.0, 0.02, 0.01, 0},    /* inside, in the air, down at x- */
        };
        static const char *vn[5] = {"below", "side x-", "side z+", "corner", "inside"};
        for (int v = 0; v < 5; v++) {
            const double *q = views[v];
            view(&c, q[0], q[1], q[2], q[3], q[4], q[5], (int)q[6]);
            snprintf(name, sizeof name, "%s, %s", kind, vn[v]);
            check_view(r, s, &c, name, 1);
        }
        /* The slab test's degenerate rays (docs/raycast-walls.md, "Degenerate rays"): one
         * pixel, whose ray is the camera's forward axis exactly in the reference and in the
         * shader (w = h = 1: the corner rays are mirror images, so D0 + Dx/2 + Dy/2 loses
         * nothing), from an eye on a face's plane along that plane (a direction component
         * exactly 0 with the origin on the slab's boundary), on an edge of the box, and from
         * outside looking away; and from inside the water at the glass, which sees nothing in
         * the reference (the eye is inside the surface) and must see nothing in GL either.
         * The coordinates are floats, as the box's faces are (0.06f, not 0.06). */
        static const struct {
            double v[7];
            int hits;
            const char *name;
        } edge_views[] = {
            {{-0.15f, 0.03f, 0.0f, 0.03f, 0.03f, 0.0f, 0}, 1, "eye on the z- plane, along it"},
            {{-0.15f, 0.03f, 0.06f, 0.03f, 0.03f, 0.06f, 0}, 1, "eye on the z+ plane, along it"},
            {{-0.15f, 0.0f, 0.03f, 0.03f, 0.0f, 0.03f, 0}, 1, "eye on the floor's plane, along it"},
            {{-0.15f, 0.0f, 0.0f, 0.03f, 0.0f, 0.0f, 0}, 1, "eye on an edge line, along it"},
            {{0.03f, 0.09f, 0.0f, 0.03f, 0.0f, 0.0f, 1}, 1, "eye on the z- face, down it"},
            {{0.0f, 0.09f, 0.03f, 0.0f, 0.0f, 0.03f, 1}, 1, "eye on the x- face, down it"},
            {{0.0f, 0.09f, 0.0f, 0.0f, 0.0f, 0.0f, 1}, 1, "eye on the tank's edge, down it"},
            {{0.0f, 0.03f, 0.03f, 0.06f, 0.03f, 0.03f, 0}, 0, "in the water on the x- face, in"},
            {{0.0f, 0.03f, 0.0f, 0.0f, 0.03f, 0.06f, 0}, 0, "in the water on an edge, along it"},
            {{0.03f, 0.0f, 0.0f, 0.03f, 0.0f, 0.06f, 0}, 0, "in the water on the floor's edge"},
            {{-0.15f, 0.03f, 0.03f, -0.3f, 0.03f, 0.03f, 0}, 0, "eye outside, looking away"},
            {{-0.15f, 0.03f, 0.0f, -0.3f, 0.03f, 0.0f, 0}, 0, "eye outside on the z- plane, away"},
            {{0.0f, 0.03f, 0.03f, -0.2f, 0.03f, 0.03f, 0}, 0, "eye on the x- face, looking out"},
        };
        for (size_t v = 0; v < sizeof edge_views / sizeof edge_views[0]; v++) {
            const double *q = edge_views[v].v;
            view(&c, q[0], q[1], q[2], q[3], q[4], q[5], (int)q[6]);
            c.width = c.height = 1;
            snprintf(name, sizeof name, "%s, %s", kind, edge_views[v].name);
            check_view(r, s, &c, name, edge_views[v].hits);
        }
    }
    core_nodeset_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_walls");
}
