/* sweep_measure.c: how one configuration is timed and scored.
 *
 * Ray caster. A warm-up frame first (it compiles the shader variant and builds the lists),
 * then two timed series, each the median of up to `repeat` frames (fewer once the series has
 * used `budget_ms`, at least one): (1) the same scene again, which the renderer's cache
 * recognises, so only the box sort and the GL work remain: "ms_frame"; (2) a new scene every
 * frame, alternating two copies of the nodes at different addresses, so that the node
 * upload, the term lists, the culling flags and the ambient grid are rebuilt as they are for
 * every frame of a running simulation: "ms_new". Each frame is timed on the wall clock from
 * rc_render to the return of glFinish (llvmpipe: the GL work runs on the CPU, so wall time is
 * what a viewer pays). Each measurement starts on the copy the renderer's cache holds, so that a
 * scene whose preparation is slow costs one rebuild per configuration, not three. The error is
 * measured on the last frame's read-back (the image is the same in both series: the cache never
 * changes a pixel).
 *
 * Marching cubes. Every frame is a new scene: extraction (mesh_mcubes_extract) then the CPU
 * rasteriser (mesh_raster, single thread) with the same camera; ms_frame = ms_new = the
 * median of the sums, the two parts' medians reported beside it.
 */
#include "sweep.h"

#include "bench_stats.h"

#include "gl.h"
#include "mcubes.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct sw_bufs {
    uint8_t *mask;
    float *depth, *normal;
} sw_bufs;

static void bufs_alloc(sw_bufs *b, const core_camera *cam)
{
    size_t np = (size_t)cam->width * (size_t)cam->height;
    b->mask = xmalloc_array(np, 1);
    b->depth = xmalloc_array(np, sizeof *b->depth);
    b->normal = xmalloc_array(np * 3, sizeof *b->normal);
}

static void bufs_free(sw_bufs *b)
{
    free(b->mask);
    free(b->depth);
    free(b->normal);
}

static void fail(sw_result *res, int status, const char *why)
{
    res->status = status;
    snprintf(res->reason, sizeof res->reason, "%s", why);
}

/* One timed frame of the ray caster; returns wall ms, or NAN on failure. */
static double rc_frame(rc_renderer *r, const core_nodeset *s, const core_camera *cam,
                       const rc_opts *o, rc_stats *st)
{
    double t0 = bench_clock_ms(CLOCK_MONOTONIC);
    if (rc_render(r, s, cam, o, st) != 0)
        return NAN;
    glFinish();
    return bench_clock_ms(CLOCK_MONOTONIC) - t0;
}

void sw_measure_raycast(sw_gl *g, const core_nodeset *s0, const core_nodeset *s1,
                        const core_camera *cam, const core_cpuref_image *ref, const sw_timing *tm,
                        sw_result *res)
{
    rc_renderer *r = g->r;
    /* start on the copy the cache holds, so the warm-up rebuilds nothing it need not */
    const core_nodeset *scene = g->cached == s1 ? s1 : s0, *twin = scene == s0 ? s1 : s0;
    const rc_opts *o = &res->cfg->opts;
    if (o->sum == RC_SUM_BRUTE && scene->count > tm->brute_max) {
        char why[96];
        snprintf(why, sizeof why, "brute force skipped above %u nodes (--brute-max)",
                 tm->brute_max);
        fail(res, 1, why);
        return;
    }
    rc_set_early_out(r, 1);
    int n = tm->repeat;
    double *wall = xmalloc_array((size_t)n, sizeof *wall);
    double *gpu = xmalloc_array((size_t)n, sizeof *gpu);
    double *prep = xmalloc_array((size_t)n, sizeof *prep);
    rc_stats st;
    g->cached = scene;
    if (!isfinite(rc_frame(r, scene, cam, o, &st))) {
        fail(res, -1, "rc_render failed");
        goto out;
    }
    int k = 0;
    rc_set_timer_query(r, 1); /* ms_timer_query, from these frames only */
    for (double used = 0.0; k < n && (k == 0 || used < tm->budget_ms); k++) {
        wall[k] = rc_frame(r, scene, cam, o, &st);
        if (!isfinite(wall[k])) {
            fail(res, -1, "rc_render failed");
            goto out;
        }
        gpu[k] = st.ms_gpu;
        used += wall[k];
    }
    rc_set_timer_query(r, 0);
    res->frames = k;
    res->ms_frame = bench_median(wall, k);
    res->ms_gpu = bench_median(gpu, k);
    res->st = st;
    k = 0;
    for (double used = 0.0; k < n && (k == 0 || used < tm->budget_ms); k++) {
        g->cached = k % 2 ? scene : twin;
        wall[k] = rc_frame(r, g->cached, cam, o, &st);
        if (!isfinite(wall[k])) {
            fail(res, -1, "rc_render failed");
            goto out;
        }
        prep[k] = st.ms_cpu;
        used += wall[k];
    }
    res->frames += k;
    res->ms_new = bench_median(wall, k);
    res->ms_prep = bench_median(prep, k);
    sw_bufs b;
    bufs_alloc(&b, cam);
    if (rc_read(r, NULL, b.depth, b.normal, b.mask) != 0)
        fail(res, -1, "rc_read failed");
    else if (core_metrics_compare(ref, b.mask, b.depth, b.normal, ref->r_min, &res->m) != 0)
        fail(res, -1, "core_metrics_compare failed");
    bufs_free(&b);
out:
    free(wall);
    free(gpu);
    free(prep);
}

void sw_measure_mcubes(const core_nodeset *scene, const core_camera *cam,
                       const core_cpuref_image *ref, const sw_timing *tm, sw_result *res)
{
    int n = tm->repeat;
    double *tot = xmalloc_array((size_t)n, sizeof *tot);
    double *ext = xmalloc_array((size_t)n, sizeof *ext);
    double *ras = xmalloc_array((size_t)n, sizeof *ras);
    mesh_tris *mesh = mesh_tris_create();
    mesh_mcubes_opts mo = mesh_mcubes_opts_default();
    mo.n = res->cfg->mc_n;
    sw_bufs b;
    bufs_alloc(&b, cam);
    int k = 0;
    for (double used = 0.0; k < n && (k == 0 || used < tm->budget_ms); k++) {
        double t0 = bench_clock_ms(CLOCK_MONOTONIC);
        int rc = mesh_mcubes_extract(scene, &mo, mesh, NULL);
        double t1 = bench_clock_ms(CLOCK_MONOTONIC);
        if (rc == 0)
            rc = mesh_raster(mesh, cam, b.mask, b.depth, b.normal);
        double t2 = bench_clock_ms(CLOCK_MONOTONIC);
        if (rc != 0) {
            fail(res, -1, rc == -E2BIG ? "mesh too large" : "marching cubes failed");
            goto out;
        }
        ext[k] = t1 - t0;
        ras[k] = t2 - t1;
        tot[k] = t2 - t0;
        used += tot[k];
    }
    res->frames = k;
    res->ms_frame = res->ms_new = bench_median(tot, k);
    res->ms_extract = bench_median(ext, k);
    res->ms_raster = bench_median(ras, k);
    res->mc_tris = mesh->ntris;
    if (core_metrics_compare(ref, b.mask, b.depth, b.normal, ref->r_min, &res->m) != 0)
        fail(res, -1, "core_metrics_compare failed");
out:
    bufs_free(&b);
    mesh_tris_destroy(mesh);
    free(tot);
    free(ext);
    free(ras);
}
