/* bench_raycast.c: ms per frame of the GL ray caster, every mode in one process (exact+safe
 * also without interior culling, `exact-safe-nocull`; with the scene drawn around the fluid,
 * `exact-safe-scene`, and with the water preset, `exact-safe-water`; --modes picks a subset), on
 * the poster's 100-node cluster (512^2) and on 10k and 100k node fluid-like lattice blocks
 * (640x480, 1280x720). Medians of --frames timed frames after one warm-up frame (which
 * also compiles the shader variant and builds the lists). Writes CSV (--out, default
 * stdout). Not a test: numbers depend on the machine; run with LP_NUM_THREADS set.
 */
#include "../tests/rc_test_util.h"
#include "gl.h"

#include <time.h>

typedef struct mode {
    const char *name;
    rc_sum sum;
    rc_solver solver;
    int early_out;
    int cull;           /* interior culling (rc_opts.cull_interior) */
    rc_shading shading; /* 0 = glossy, the opaque default */
    int scene;          /* draw a tank (the bounds) and the floor around the fluid */
} mode;

static const mode modes[] = {
    {"exact-safe", RC_SUM_EXACT, RC_SOLVER_SAFE, 1, 1, RC_SHADE_GLOSSY, 0},
    {"exact-safe-nocull", RC_SUM_EXACT, RC_SOLVER_SAFE, 1, 0, RC_SHADE_GLOSSY, 0},
    {"exact-safe-noearly", RC_SUM_EXACT, RC_SOLVER_SAFE, 0, 1, RC_SHADE_GLOSSY, 0},
    {"exact-newton", RC_SUM_EXACT, RC_SOLVER_NEWTON, 1, 1, RC_SHADE_GLOSSY, 0},
    {"knn16-newton", RC_SUM_KNN, RC_SOLVER_NEWTON, 1, 1, RC_SHADE_GLOSSY, 0},
    {"ambient-newton", RC_SUM_AMBIENT, RC_SOLVER_NEWTON, 1, 1, RC_SHADE_GLOSSY, 0},
    {"brute-safe", RC_SUM_BRUTE, RC_SOLVER_SAFE, 1, 1, RC_SHADE_GLOSSY, 0},
    /* the picture: scene drawing (compositing pass only) and the water preset (its exit
     * cast, a second solve per box fragment without the early-out, plus compositing) */
    {"exact-safe-scene", RC_SUM_EXACT, RC_SOLVER_SAFE, 1, 1, RC_SHADE_GLOSSY, 1},
    {"exact-safe-water", RC_SUM_EXACT, RC_SOLVER_SAFE, 1, 1, RC_SHADE_WATER, 1},
};

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* Whether name is one of the comma-separated names in list. */
static int mode_listed(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; *p;) {
        size_t len = strcspn(p, ",");
        if (len == n && !strncmp(p, name, n))
            return 1;
        p += len;
        if (*p == ',')
            p++;
    }
    return 0;
}

static void usage(FILE *f)
{
    fprintf(f, "usage: blobcast-bench-raycast [--out FILE] [--frames N] [--quick] "
               "[--brute-max NODES] [--noearly-max NODES] [--approx-max NODES]\n"
               "       [--scene-file FILE]... [--no-builtin] [--modes LIST]\n"
               "  --scene-file a node file (nodeset.h format), run at 640x480 and 1280x720\n"
               "  --no-builtin only the --scene-file scenes\n"
               "  --modes LIST only these modes (comma-separated names, e.g. "
               "exact-safe,exact-safe-nocull)\n"
               "  --quick      poster and 10k at 640x480 only\n"
               "  --brute-max  skip the brute-force pass above this many nodes (default 1000)\n"
               "  --noearly-max, --approx-max  the same for the early-out-off run and for\n"
               "               knn/ambient (default 20000 each)\n");
}

int main(int argc, char **argv)
{
    const char *out = NULL;
    int frames = 5, quick = 0;
    unsigned brute_max = 1000, noearly_max = 20000, approx_max = 20000;
    const char *files[8];
    int nfiles = 0, no_builtin = 0;
    const char *only = NULL; /* --modes: comma-separated mode names */
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            out = argv[++i];
        } else if (!strcmp(argv[i], "--frames") && i + 1 < argc) {
            frames = atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--brute-max") && i + 1 < argc) {
            brute_max = (unsigned)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--approx-max") && i + 1 < argc) {
            approx_max = (unsigned)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--noearly-max") && i + 1 < argc) {
            noearly_max = (unsigned)atoi(argv[++i]);
        } else if (!strcmp(argv[i], "--scene-file") && i + 1 < argc && nfiles < 8) {
            files[nfiles++] = argv[++i];
        } else if (!strcmp(argv[i], "--modes") && i + 1 < argc) {
            only = argv[++i];
        } else if (!strcmp(argv[i], "--no-builtin")) {
            no_builtin = 1;
        } else if (!strcmp(argv[i], "--quick")) {
            quick = 1;
        } else {
            fprintf(stderr, "blobcast-bench-raycast: bad argument '%s' (see --help)\n", argv[i]);
            return 2;
        }
    }
    if (frames < 1 || frames > 1000) {
        fprintf(stderr, "blobcast-bench-raycast: --frames must be 1..1000\n");
        return 2;
    }
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f) {
        fprintf(stderr, "blobcast-bench-raycast: cannot write %s\n", out);
        return 1;
    }
    glctx *ctx = NULL;
    char err[256];
    if (rct_context(&ctx, 64, 64, err, sizeof err) != 0) {
        fprintf(stderr, "blobcast-bench-raycast: no GL context: %s\n", err);
        return 1;
    }
    rc_renderer *r = NULL;
    if (rc_renderer_create(&r, err, sizeof err) != 0) {
        fprintf(stderr, "blobcast-bench-raycast: %s\n", err);
        return 1;
    }
    const char *lp = getenv("LP_NUM_THREADS");
    fprintf(f, "# %s, LP_NUM_THREADS=%s\n", glctx_describe(ctx), lp ? lp : "(unset)");
    fprintf(f, "scene,nodes,width,height,mode,median_ms,fps,min_ms,gpu_ms,cpu_ms,boxes_drawn,"
               "boxes_culled,fragments,mean_iters,prepare_ms\n");
    struct {
        const char *name;
        int nx, ny, nz, w, h;
    } cases[] = {
        {"poster100", 0, 0, 0, 512, 512},     {"block10k", 25, 16, 25, 640, 480},
        {"block10k", 25, 16, 25, 1280, 720},  {"block100k", 50, 40, 50, 640, 480},
        {"block100k", 50, 40, 50, 1280, 720},
    };
    int nbuiltin = no_builtin ? 0 : (quick ? 2 : (int)(sizeof cases / sizeof cases[0]));
    int ncases = nbuiltin + 2 * nfiles;
    rc_scene *s = rc_scene_create();
    double *ms = malloc(sizeof(double) * (size_t)frames);
    for (int ci = 0; ci < ncases; ci++) {
        const char *name;
        int cw, ch;
        if (ci < nbuiltin) {
            name = cases[ci].name;
            cw = cases[ci].w;
            ch = cases[ci].h;
            if (cases[ci].nx)
                rct_block(s, cases[ci].nx, cases[ci].ny, cases[ci].nz, 0.05, 99);
            else
                rct_poster(s, 100, 12345);
        } else {
            /* node files (e.g. bench/scenes/dambreak10k.csv), each at 640x480 and 1280x720 */
            int fi = (ci - nbuiltin) / 2, big = (ci - nbuiltin) % 2;
            name = files[fi];
            cw = big ? 1280 : 640;
            ch = big ? 720 : 480;
            if (rc_scene_load_nodes(s, files[fi], -1.0f, -1.0f, err, sizeof err) != 0) {
                fprintf(stderr, "blobcast-bench-raycast: %s\n", err);
                return 1;
            }
            const char *slash = strrchr(name, '/');
            name = slash ? slash + 1 : name;
        }
        rc_camera c;
        rct_camera(&c, s, cw, ch);
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            const mode *m = &modes[mi];
            if (only && !mode_listed(only, m->name))
                continue;
            if (m->sum == RC_SUM_BRUTE && s->count > brute_max)
                continue;
            if (!m->early_out && s->count > noearly_max)
                continue;
            if ((m->sum == RC_SUM_KNN || m->sum == RC_SUM_AMBIENT) && s->count > approx_max)
                continue;
            rc_opts o = rc_opts_default();
            o.sum = m->sum;
            o.solver = m->solver;
            o.cull_interior = m->cull;
            o.shading = m->shading;
            rc_look look;
            rc_look_default(&look);
            look.scene = m->scene;
            if (m->scene)
                geom_set_tank(&look.geom, s->bounds_min, s->bounds_max);
            rc_set_look(r, &look);
            rc_set_early_out(r, m->early_out);
            rc_stats st;
            double t0 = now_ms();
            if (rc_render(r, s, &c, &o, &st) != 0) {
                fprintf(stderr, "blobcast-bench-raycast: render failed (%s %s)\n", name, m->name);
                return 1;
            }
            glFinish();
            double prep = now_ms() - t0;
            double gpu = 0, cpu = 0;
            for (int k = 0; k < frames; k++) {
                t0 = now_ms();
                rc_render(r, s, &c, &o, &st);
                glFinish();
                ms[k] = now_ms() - t0;
                gpu += st.ms_gpu;
                cpu += st.ms_cpu;
            }
            double mn = ms[0];
            for (int k = 1; k < frames; k++)
                mn = ms[k] < mn ? ms[k] : mn;
            qsort(ms, (size_t)frames, sizeof *ms, cmp_d);
            double med = ms[frames / 2];
            fprintf(f, "%s,%u,%d,%d,%s,%.2f,%.2f,%.2f,%.2f,%.2f,%lu,%lu,%lu,%.2f,%.1f\n", name,
                    s->count, c.width, c.height, m->name, med, 1000.0 / med, mn, gpu / frames,
                    cpu / frames, (unsigned long)st.boxes_drawn, (unsigned long)st.boxes_culled,
                    (unsigned long)st.fragments, st.mean_iters, prep);
            fflush(f);
        }
    }
    rc_set_early_out(r, 1);
    free(ms);
    rc_scene_destroy(s);
    rc_renderer_destroy(r);
    glctx_destroy(ctx);
    if (out)
        fclose(f);
    return 0;
}
