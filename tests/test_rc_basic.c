/* test_rc_basic.c: the GL ray caster on cases with a closed form, and bad input.
 *
 * A lone node renders as the sphere of radius rho = R sqrt(1 - sqrt(T/s)) (bounded field)
 * or with the classic field the same sphere (S = K there too): the depth of every pixel
 * matches the analytic ray-sphere distance to 1e-5 R, with either solver, and coverage
 * matches except for pixels whose ray passes within 1e-3 R of the silhouette. Bad input
 * (no nodes, coincident nodes, radii from 1e-4 to 1e3, the camera inside the fluid) gives
 * no error, no crash and no NaN. No GL context is a failure.
 */
#include "aniso_test_util.h"
#include "check.h"
#include "gl.h"
#include "rc_renderer.h"
#include "rc_test_util.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define W 128
#define H 128
#define NORMAL_MAX_DEG 0.04 /* achieved <= 0.0122 deg */

static void check_sphere(rc_renderer *r, core_field field, rc_solver solver, double R)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.3f;
    s->field = field;
    core_nodeset_add(s, 0.1f * (float)R, -0.05f * (float)R, 0.0f, (float)R, 1.0f, 0.0f);
    double rho = core_iso_radius(R, 1.0, 0.3);
    core_camera c;
    rct_camera(&c, s, W, H);
    rc_opts o = rc_opts_default();
    o.solver = solver;
    float *depth, *normal;
    uint8_t *mask;
    rc_stats st;
    int rc = rct_render_read(r, s, &c, &o, &st, &depth, &normal, &mask);
    CHECK(rc == 0, "render: expected 0, got %d", rc);
    long hits = 0, bad_cov = 0, bad_depth = 0, bad_normal = 0;
    double emax = 0.0, nmax = 0.0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double o3[3], d[3];
            core_camera_ray(&c, i + 0.5, j + 0.5, o3, d);
            double p[3] = {s->nodes[0].x, s->nodes[0].y, s->nodes[0].z}, op[3];
            for (int k = 0; k < 3; k++)
                op[k] = p[k] - o3[k];
            double tc = op[0] * d[0] + op[1] * d[1] + op[2] * d[2];
            double b2 = op[0] * op[0] + op[1] * op[1] + op[2] * op[2] - tc * tc;
            size_t px = (size_t)j * W + i;
            int expect = b2 < rho * rho;
            double miss = fabs(sqrt(b2) - rho);
            if (expect != (mask[px] != 0)) {
                if (miss > 1e-3 * R)
                    bad_cov++;
                continue;
            }
            if (!expect)
                continue;
            hits++;
            double t = tc - sqrt(rho * rho - b2);
            double e = fabs(depth[px] - t) / R;
            emax = e > emax ? e : emax;
            if (e > 1e-5) /* achieved <= 2.7e-6 R */
                bad_depth++;
            double x[3], n[3], l = 0.0, dot = 0.0;
            for (int k = 0; k < 3; k++) {
                x[k] = o3[k] + t * d[k];
                n[k] = (x[k] - p[k]) / rho;
            }
            for (int k = 0; k < 3; k++) {
                dot += n[k] * normal[3 * px + k];
                l += normal[3 * px + k] * normal[3 * px + k];
            }
            double ang = l > 0 ? acos(fmin(1.0, dot / sqrt(l))) * 180 / M_PI : 180.0;
            nmax = ang > nmax ? ang : nmax;
            if (!(ang <= NORMAL_MAX_DEG))
                bad_normal++;
        }
    printf("sphere R=%g field=%d solver=%d: %ld hits, max depth error %.3g R, max normal error "
           "%.3g deg, %lu frags\n",
           R, field, solver, hits, emax, nmax, (unsigned long)st.fragments);
    CHECK(hits > W * H / 50, "sphere covers too few pixels: %ld", hits);
    CHECK(bad_cov == 0, "coverage: expected 0 mismatches away from the silhouette, got %ld",
          bad_cov);
    CHECK(bad_depth == 0, "depth: expected |t - t_sphere| <= 1e-5 R, %ld pixels beyond (max %g)",
          bad_depth, emax);
    CHECK(bad_normal == 0, "normal: expected within %g deg of radial, %ld pixels beyond (max %g)",
          NORMAL_MAX_DEG, bad_normal, nmax);
    free(depth);
    free(normal);
    free(mask);
    core_nodeset_destroy(s);
}

static long count_nan(const float *v, size_t n)
{
    long k = 0;
    for (size_t i = 0; i < n; i++)
        k += isnan(v[i]) || isinf(v[i]);
    return k;
}

static void check_sane(rc_renderer *r, const core_nodeset *s, const core_camera *c,
                       const char *what, long *hits)
{
    rc_sum sums[2] = {RC_SUM_EXACT, RC_SUM_BRUTE};
    rc_solver solvers[2] = {RC_SOLVER_SAFE, RC_SOLVER_NEWTON};
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) {
            rc_opts o = rc_opts_default();
            o.sum = sums[a];
            o.solver = solvers[b];
            float *depth, *normal;
            uint8_t *mask;
            int rc = rct_render_read(r, s, c, &o, NULL, &depth, &normal, &mask);
            CHECK(rc == 0, "%s (sum %d solver %d): render expected 0, got %d", what, a, b, rc);
            size_t np = (size_t)c->width * c->height;
            long nan = count_nan(depth, np) + count_nan(normal, np * 3), h = 0;
            for (size_t i = 0; i < np; i++)
                h += mask[i] != 0;
            CHECK(nan == 0, "%s (sum %d solver %d): expected no NaN/Inf, got %ld", what, a, b, nan);
            if (a == 0 && b == 0 && hits)
                *hits = h;
            free(depth);
            free(normal);
            free(mask);
        }
}

static void check_bad_input(rc_renderer *r)
{
    core_nodeset *s = core_nodeset_create();
    core_camera c;
    memset(&c, 0, sizeof c);
    c.width = 64;
    c.height = 48;
    c.fov_deg = 40;
    c.eye[2] = 5;
    c.up[1] = 1;
    c.znear = 0.1;
    c.zfar = 100;
    long hits = -1;
    check_sane(r, s, &c, "zero nodes", &hits);
    CHECK(hits == 0, "zero nodes: expected no hit, got %ld", hits);

    core_nodeset_add(s, 0, 0, 0, 1.0f, 1.0f, 0);
    check_sane(r, s, &c, "one node", &hits);
    CHECK(hits > 0, "one node: expected hits");
    for (int i = 0; i < 5; i++)
        core_nodeset_add(s, 0, 0, 0, 1.0f, 1.0f, 0);
    check_sane(r, s, &c, "coincident nodes", &hits);
    CHECK(hits > 0, "coincident nodes: expected hits");

    core_nodeset_clear(s);
    const float radii[] = {1e-4f, 1e-3f, 1e-2f, 0.1f, 1.0f, 10.0f, 100.0f, 1000.0f};
    for (int i = 0; i < 8; i++)
        core_nodeset_add(s, (float)(i - 4), 0.0f, 0.0f, radii[i], 1.0f, 0);
    rct_camera(&c, s, 64, 48);
    check_sane(r, s, &c, "radii 1e-4..1e3", &hits);
    CHECK(hits > 0, "radii 1e-4..1e3: expected hits");

    /* camera inside a fluid block */
    rct_block(s, 8, 8, 8, 0.1, 7);
    memset(&c, 0, sizeof c);
    c.width = 64;
    c.height = 48;
    c.fov_deg = 60;
    c.at[2] = -1;
    c.up[1] = 1;
    c.znear = 0.01;
    c.zfar = 10;
    check_sane(r, s, &c, "camera inside the fluid", NULL);

    /* invalid arguments are refused */
    rc_opts o = rc_opts_default();
    o.iters = 0;
    CHECK(rc_render(r, s, &c, &o, NULL) == -EINVAL, "iters 0 should be -EINVAL");
    c.width = 0;
    CHECK(rc_render(r, s, &c, NULL, NULL) == -EINVAL, "width 0 should be -EINVAL");
    core_nodeset_destroy(s);
}

/* rc_present copies the colour into the bound draw framebuffer: the context's offscreen
 * target must then read back exactly what rc_read returns. */
static void check_present(rc_renderer *r, glctx *ctx)
{
    core_nodeset *s = core_nodeset_create();
    rct_poster(s, 30, 3);
    core_camera c;
    rct_camera(&c, s, W, H);
    int rc = rc_render(r, s, &c, NULL, NULL);
    CHECK(rc == 0, "present: render expected 0, got %d", rc);
    uint8_t *a = xmalloc_array((size_t)W * H, 4), *b = xmalloc_array((size_t)W * H, 4);
    rc_read(r, a, NULL, NULL, NULL);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, glctx_framebuffer(ctx));
    rc_present(r, W, H);
    glFinish();
    rc = glctx_read_pixels(ctx, b);
    CHECK(rc == 0, "present: read_pixels expected 0, got %d", rc);
    long diff = 0, lit = 0;
    for (size_t i = 0; i < (size_t)W * H * 4; i++) {
        diff += a[i] != b[i];
        lit += a[i] != 0;
    }
    CHECK(lit > 0, "present: the render should not be blank");
    CHECK(diff == 0, "present: expected the presented colour to equal rc_read's, %ld bytes differ",
          diff);
    free(a);
    free(b);
    core_nodeset_destroy(s);
}

/* A scene changed behind the same pointer (the front node moved along y, then its radius grown)
 * is drawn as the changed scene: the renderer's cache (a hash of the nodes) notices, and the
 * lists rebuilt into the buffer the previous frame read (queued, not waited for: no stats)
 * give the image a fresh scene pointer gives. */
static void check_changed_scene(rc_renderer *r)
{
    core_nodeset *s = core_nodeset_create(), *fresh = core_nodeset_create();
    rct_poster(s, 40, 9);
    core_camera c;
    rct_camera(&c, s, W, H);
    size_t np = (size_t)W * H;
    float *before = xmalloc_array(np, sizeof *before), *got = xmalloc_array(np, sizeof *got),
          *want = xmalloc_array(np, sizeof *want);
    uint32_t near = 0; /* the node nearest the eye: its ball shows */
    double dmin = INFINITY;
    for (uint32_t i = 0; i < s->count; i++) {
        double dx = s->nodes[i].x - c.eye[0], dy = s->nodes[i].y - c.eye[1],
               dz = s->nodes[i].z - c.eye[2], d = dx * dx + dy * dy + dz * dz;
        near = d < dmin ? i : near;
        dmin = d < dmin ? d : dmin;
    }
    CHECK(rc_render(r, s, &c, NULL, NULL) == 0, "changed scene: first render failed");
    rc_read(r, NULL, before, NULL, NULL);
    for (int step = 0; step < 2; step++) {
        if (step == 0)
            s->nodes[near].y += 0.5f * s->nodes[near].r;
        else
            s->nodes[near].r *= 1.2f;
        int rc = rc_render(r, s, &c, NULL, NULL);
        CHECK(rc == 0, "changed scene %d: render expected 0, got %d", step, rc);
        rc_read(r, NULL, got, NULL, NULL);
        core_nodeset_clear(fresh);
        fresh->threshold = s->threshold;
        fresh->field = s->field;
        for (uint32_t i = 0; i < s->count; i++) {
            const core_node *a = &s->nodes[i];
            core_nodeset_add(fresh, a->x, a->y, a->z, a->r, a->s, a->attr);
        }
        rc = rc_render(r, fresh, &c, NULL, NULL);
        CHECK(rc == 0, "changed scene %d: fresh render expected 0, got %d", step, rc);
        rc_read(r, NULL, want, NULL, NULL);
        long moved = 0, diff = 0;
        for (size_t i = 0; i < np; i++) {
            moved += memcmp(&want[i], &before[i], sizeof want[i]) != 0;
            diff += memcmp(&want[i], &got[i], sizeof want[i]) != 0;
        }
        CHECK(moved > 0, "changed scene %d: the change should move some pixels", step);
        CHECK(diff == 0,
              "changed scene %d: expected the image of the changed scene, %ld of %zu "
              "pixels differ",
              step, diff, np);
        memcpy(before, want, np * sizeof *want);
        /* back to s for the next step: its cache is fresh's now */
        CHECK(rc_render(r, s, &c, NULL, NULL) == 0, "changed scene %d: render failed", step);
    }
    free(before);
    free(got);
    free(want);
    core_nodeset_destroy(fresh);
    core_nodeset_destroy(s);
}

/* Renders s mapped, then uploaded, then mapped again (the buffers made anew both ways) and
 * checks the three images are the same, bit for bit. */
static void check_mapping_scene(rc_renderer *r, const core_nodeset *s, const char *what)
{
    core_camera c;
    rct_camera(&c, s, W, H);
    size_t np = (size_t)W * H;
    float *d[3], *nm[3];
    for (int k = 0; k < 3; k++) {
        d[k] = xmalloc_array(np, sizeof *d[k]);
        nm[k] = xmalloc_array(np * 3, sizeof *nm[k]);
        rc_set_list_mapping(r, k != 1);
        CHECK(rc_render(r, s, &c, NULL, NULL) == 0, "%s: render %d failed", what, k);
        rc_read(r, NULL, d[k], nm[k], NULL);
    }
    rc_set_list_mapping(r, 1);
    long hits = 0, diff[2] = {0, 0};
    for (size_t i = 0; i < np; i++) {
        hits += d[0][i] > 0.0f;
        for (int k = 1; k < 3; k++)
            diff[k - 1] += memcmp(&d[0][i], &d[k][i], sizeof d[0][i]) != 0 ||
                           memcmp(&nm[0][3 * i], &nm[k][3 * i], 3 * sizeof *nm[k]) != 0;
    }
    CHECK(hits > 0, "%s: the block should cover some pixels", what);
    CHECK(diff[0] == 0 && diff[1] == 0,
          "%s: expected the same depth and normals mapped, uploaded and mapped again; "
          "%ld and %ld of %zu pixels differ",
          what, diff[0], diff[1], np);
    for (int k = 0; k < 3; k++) {
        free(d[k]);
        free(nm[k]);
    }
}

/* The lists, node records and kernel texels written into mapped buffers (llvmpipe's default)
 * and built apart, then uploaded (a discrete GPU's path) give the same image, bit for bit;
 * on scenes large enough for two threads (the lists' parts with a gap between them in the
 * mapped buffer; the kernels' node preparation by halves): spheres, and kernels of random
 * shapes whose strengths change in runs (the preparation keeps rho while they repeat). */
static void check_list_mapping(rc_renderer *r)
{
    core_nodeset *s = core_nodeset_create();
    rct_block(s, 18, 16, 16, 0.05, 21); /* 4608 nodes */
    check_mapping_scene(r, s, "list mapping, spheres");
    uint64_t rng = 77;
    float *g = xmalloc_array(s->count, 6 * sizeof *g);
    for (uint32_t i = 0; i < s->count; i++) {
        aniso_random_matrix(&rng, s->nodes[i].r, 1.0 + 3.0 * check_urand(&rng), (int)(i % 3),
                            g + 6 * (size_t)i);
        s->nodes[i].s = (i / 5) % 3 == 0 ? 1.0f : ((i / 5) % 3 == 1 ? 0.7f : 1.6f);
    }
    aniso_scene_attach(s, g);
    free(g);
    check_mapping_scene(r, s, "list mapping, kernels");
    core_nodeset_destroy(s);
}

/* The scene hash (rc_scene_hash) changes when any one 32-bit word of the nodes or of the
 * kernels' matrices changes (one bit flipped, in turn, over all of them: the 64-byte blocks
 * and the last words after them), or the threshold or the field, and is the same again once
 * the word is back. 37 nodes: 1 184 bytes of nodes and 888 of matrices, neither a multiple of
 * 64. */
static void check_scene_hash(void)
{
    core_nodeset *s = core_nodeset_create();
    rct_poster(s, 37, 5);
    uint64_t rng = 0x3c6ef372u;
    aniso_give_kernels(&rng, s, 4.0);
    uint64_t h0 = rc_scene_hash(s);
    long same = 0, back = 0, words = 0;
    unsigned char *part[2] = {(unsigned char *)s->nodes, (unsigned char *)s->aniso};
    size_t len[2] = {(size_t)s->count * sizeof *s->nodes, (size_t)s->count * 6 * sizeof *s->aniso};
    for (int q = 0; q < 2; q++)
        for (size_t i = 0; i + 4 <= len[q]; i += 4, words++) {
            part[q][i + (words % 4)] ^= (unsigned char)(1u << (words % 8));
            same += rc_scene_hash(s) == h0;
            part[q][i + (words % 4)] ^= (unsigned char)(1u << (words % 8));
            back += rc_scene_hash(s) != h0;
        }
    CHECK(words == 37 * 14 && same == 0 && back == 0,
          "scene hash: expected every one of the %d words to change it when flipped and restore "
          "it when back, got %ld words, %ld unchanged, %ld not restored",
          37 * 14, words, same, back);
    s->threshold *= 1.0001f;
    int thr = rc_scene_hash(s) != h0;
    s->threshold /= 1.0001f;
    s->field = s->field == CORE_FIELD_BOUNDED ? CORE_FIELD_CLASSIC : CORE_FIELD_BOUNDED;
    CHECK(thr && rc_scene_hash(s) != h0,
          "scene hash: the threshold (%d) and the field should "
          "change it",
          thr);
    core_nodeset_destroy(s);
}

/* rc_set_prepared's hook: how often it ran, and whether the scene was prepared then. */
typedef struct prepared_log {
    rc_renderer *r;
    const core_nodeset *s;
    int calls, prepared;
} prepared_log;

static void prepared_hook(void *ctx)
{
    prepared_log *p = ctx;
    p->calls++;
    p->prepared += p->r->scene_ptr == p->s && p->r->scene_count == p->s->count;
}

/* The hook runs once a frame, after the preparation (the scene is the renderer's prepared
 * one by then), for a new scene and the same one again; none once unset. */
static void check_prepared_hook(rc_renderer *r)
{
    core_nodeset *a = core_nodeset_create(), *b = core_nodeset_create();
    rct_poster(a, 41, 3); /* not 40: the last test's scene, freed, may share its address */
    rct_poster(b, 60, 4);
    core_camera c;
    rct_camera(&c, a, W, H);
    prepared_log log = {.r = r, .s = a};
    rc_set_prepared(r, prepared_hook, &log);
    int rc = rc_render(r, a, &c, NULL, NULL);
    rc |= rc_render(r, a, &c, NULL, NULL); /* the same scene: not prepared again */
    log.s = b;
    rc |= rc_render(r, b, &c, NULL, NULL);
    rc_set_prepared(r, NULL, NULL);
    rc |= rc_render(r, a, &c, NULL, NULL);
    CHECK(rc == 0, "prepared hook: a render failed");
    CHECK(log.calls == 3 && log.prepared == 3,
          "prepared hook: expected 3 calls, each with its scene prepared; got %d calls, %d "
          "prepared",
          log.calls, log.prepared);
    core_nodeset_destroy(a);
    core_nodeset_destroy(b);
}

int main(void)
{
    glctx *ctx = NULL;
    rc_renderer *r = rct_setup(&ctx, W, H);
    if (!r)
        return test_finish("test_rc_basic");
    check_sphere(r, CORE_FIELD_BOUNDED, RC_SOLVER_SAFE, 1.0);
    check_sphere(r, CORE_FIELD_BOUNDED, RC_SOLVER_NEWTON, 1.0);
    check_sphere(r, CORE_FIELD_CLASSIC, RC_SOLVER_SAFE, 1.0);
    check_sphere(r, CORE_FIELD_BOUNDED, RC_SOLVER_SAFE, 1e-3);
    check_sphere(r, CORE_FIELD_BOUNDED, RC_SOLVER_SAFE, 500.0);
    check_present(r, ctx);
    check_changed_scene(r);
    check_prepared_hook(r);
    check_scene_hash();
    check_list_mapping(r);
    check_bad_input(r);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    return test_finish("test_rc_basic");
}
