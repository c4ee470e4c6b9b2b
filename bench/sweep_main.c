/* sweep_main.c: blobcast-bench, the speed-against-accuracy sweep (sweep.h). Parses the
 * arguments, loads the scenes, renders the references and runs every configuration,
 * then writes DIR/sweep-data.csv, DIR/sweep-summary.txt and DIR/sweep-chart.png. */
#include "sweep.h"

#include "cli.h"
#include "cpuref.h"
#include "glctx.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

#ifndef SW_SCENE_DIR
#define SW_SCENE_DIR "bench/scenes"
#endif

/* Options that take a value, for the error message of one given without it. */
#define SW_VALUED_OPTS                                                                             \
    "--scenes --out --size --repeat --budget-ms --brute-max --full-max --amb-max "                 \
    "--classic-max --mc-max "

static void usage(FILE *f)
{
    fprintf(f,
            "usage: blobcast-bench [options]\n"
            "Renders the same frames with the same camera in every configuration of the GL ray\n"
            "caster and of the marching-cubes baseline, and measures ms per frame and the error\n"
            "against the exact CPU reference. Writes DIR/sweep-data.csv, DIR/sweep-summary.txt\n"
            "and DIR/sweep-chart.png (gnuplot); a progress bar on stderr.\n"
            "  --scenes A,B,...  scene names (files %s/NAME.csv) or node CSV paths, each\n"
            "                    optionally NAME@WxH (default poster100@512x512,\n"
            "                    dambreak10k@384x288,dambreak100k@256x192)\n"
            "  --size WxH        image size of every scene (overrides @WxH)\n"
            "  --repeat N        timed frames per measurement, median (default 3; quick 1)\n"
            "  --budget-ms MS    stop repeating once a measurement used MS (default 600)\n"
            "  --brute-max N     skip the brute-force pass above N nodes (default 2000)\n"
            "  --mc-max N        largest marching-cubes grid (default 512; quick 128)\n"
            "  --full-max N      above N nodes, run only the core configurations (default\n"
            "                    5000; the others get rows marked skipped)\n"
            "  --amb-max N       largest ambient grid (default 256; quick 64)\n"
            "  --classic-max N   skip the classic field above N nodes (default 20000; quick\n"
            "                    2000), to keep the run short\n"
            "  --out DIR         output directory (default .), created if missing\n"
            "  --quick           smoke run: poster100@64x64 and dambreak1k@64x48, repeat 1\n"
            "  --list            print the rows the run would write (scene,field,config)\n"
            "  --no-plot         do not run gnuplot\n"
            "  --help            this text\n"
            "Run with LP_NUM_THREADS set (llvmpipe's threads); the CSV notes it.\n",
            SW_SCENE_DIR);
}

static int parse_int(const char *s, long lo, long hi, int *out)
{
    long v;
    if (cli_parse_long(s, lo, hi, &v))
        return -EINVAL;
    *out = (int)v;
    return 0;
}

/* Splits "a,b@WxH,c" into scenes; a name without '/' or ".csv" is looked up in the scene dir. */
static int parse_scenes(const char *list, sw_scene **out, int *n)
{
    char *copy = xstrdup(list);
    int cap = 8, cnt = 0;
    sw_scene *v = xcalloc((size_t)cap, sizeof *v);
    for (char *save = NULL, *tok = strtok_r(copy, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        if (cnt == cap) {
            cap *= 2;
            v = xrealloc_array(v, (size_t)cap, sizeof *v);
        }
        sw_scene *sc = &v[cnt];
        memset(sc, 0, sizeof *sc);
        sc->width = 256;
        sc->height = 256;
        char *at = strchr(tok, '@');
        if (at) {
            *at = 0;
            if (cli_parse_size(at + 1, 8, 4096, &sc->width, &sc->height) != 0) {
                fprintf(stderr, "blobcast-bench: bad size '%s' in --scenes (want WxH)\n", at + 1);
                free(copy);
                free(v);
                return -EINVAL;
            }
        }
        if (!*tok) {
            fprintf(stderr, "blobcast-bench: empty scene name in --scenes\n");
            free(copy);
            free(v);
            return -EINVAL;
        }
        const char *base = strrchr(tok, '/');
        base = base ? base + 1 : tok;
        snprintf(sc->name, sizeof sc->name, "%s", base);
        char *dot = strstr(sc->name, ".csv");
        if (dot)
            *dot = 0;
        if (strchr(tok, '/') || strstr(tok, ".csv"))
            snprintf(sc->path, sizeof sc->path, "%s", tok);
        else
            snprintf(sc->path, sizeof sc->path, "%s/%s.csv", SW_SCENE_DIR, tok);
        cnt++;
    }
    free(copy);
    if (!cnt) {
        fprintf(stderr, "blobcast-bench: --scenes names no scene\n");
        free(v);
        return -EINVAL;
    }
    *out = v;
    *n = cnt;
    return 0;
}

static void scene_copy(rc_scene *dst, const rc_scene *src, rc_field field)
{
    rc_scene_clear(dst);
    for (uint32_t i = 0; i < src->count; i++) {
        const rc_node *a = &src->nodes[i];
        rc_scene_add(dst, a->x, a->y, a->z, a->r, a->s, a->attr);
    }
    dst->threshold = src->threshold;
    dst->field = field;
    rc_scene_update_bounds(dst);
}

/* ---- progress bar on stderr ---- */
typedef struct sw_progress {
    int done, total, tty, last_pct;
    double t0;
} sw_progress;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void progress(sw_progress *p, const char *what)
{
    int pct = p->total ? 100 * p->done / p->total : 100;
    double el = now_s() - p->t0;
    if (p->tty) {
        char bar[31];
        int fill = pct * 30 / 100;
        for (int i = 0; i < 30; i++)
            bar[i] = i < fill ? '#' : '.';
        bar[30] = 0;
        fprintf(stderr, "\r[%s] %3d%% %d/%d %5.0fs %-44.44s", bar, pct, p->done, p->total, el,
                what);
        if (p->done == p->total)
            fputc('\n', stderr);
    } else if (pct / 10 != p->last_pct / 10 || p->done == p->total) {
        fprintf(stderr, "blobcast-bench: %3d%% (%d/%d, %.0f s) %s\n", pct, p->done, p->total, el,
                what);
    }
    p->last_pct = pct;
    fflush(stderr);
}

static void machine_line(char *buf, size_t len, glctx *ctx)
{
    char cpu[128] = "unknown CPU";
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (f) {
        char line[256];
        while (fgets(line, sizeof line, f))
            if (!strncmp(line, "model name", 10)) {
                char *c = strchr(line, ':');
                if (c) {
                    c += 2;
                    c[strcspn(c, "\n")] = 0;
                    snprintf(cpu, sizeof cpu, "%s", c);
                }
                break;
            }
        fclose(f);
    }
    struct utsname u;
    const char *sys = uname(&u) == 0 ? u.release : "?";
    const char *lp = getenv("LP_NUM_THREADS");
    snprintf(buf, len, "%s, %ld CPUs online, Linux %s, %s, LP_NUM_THREADS=%s", cpu,
             sysconf(_SC_NPROCESSORS_ONLN), sys, glctx_describe(ctx), lp ? lp : "(unset)");
}

int main(int argc, char **argv)
{
    const char *scenes_arg = NULL, *out_dir = ".";
    int size_w = 0, size_h = 0, repeat = -1, quick = 0, list = 0, plot = 1, mc_max = -1;
    int budget = 600, brute_max = 2000, classic_max = -1, amb_max = -1, full_max = 5000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (!strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--quick")) {
            quick = 1;
        } else if (!strcmp(a, "--list")) {
            list = 1;
        } else if (!strcmp(a, "--no-plot")) {
            plot = 0;
        } else if (!v) {
            char tok[64];
            snprintf(tok, sizeof tok, "%s ", a);
            fprintf(stderr, "blobcast-bench: %s '%s' (see --help)\n",
                    strncmp(a, "--", 2) || !strstr(SW_VALUED_OPTS, tok) ? "unknown option"
                                                                        : "missing value for",
                    a);
            return 2;
        } else if (!strcmp(a, "--scenes")) {
            scenes_arg = argv[++i];
        } else if (!strcmp(a, "--out")) {
            out_dir = argv[++i];
        } else if (!strcmp(a, "--size")) {
            bad = cli_parse_size(argv[++i], 8, 4096, &size_w, &size_h);
        } else if (!strcmp(a, "--repeat")) {
            bad = parse_int(argv[++i], 1, 1000, &repeat);
        } else if (!strcmp(a, "--budget-ms")) {
            bad = parse_int(argv[++i], 0, 600000, &budget);
        } else if (!strcmp(a, "--brute-max")) {
            bad = parse_int(argv[++i], 0, 100000000, &brute_max);
        } else if (!strcmp(a, "--full-max")) {
            bad = parse_int(argv[++i], 0, 100000000, &full_max);
        } else if (!strcmp(a, "--amb-max")) {
            bad = parse_int(argv[++i], 8, 512, &amb_max);
        } else if (!strcmp(a, "--classic-max")) {
            bad = parse_int(argv[++i], 0, 100000000, &classic_max);
        } else if (!strcmp(a, "--mc-max")) {
            bad = parse_int(argv[++i], 4, 1024, &mc_max);
        } else {
            fprintf(stderr, "blobcast-bench: unknown option '%s' (see --help)\n", a);
            return 2;
        }
        if (bad) {
            fprintf(stderr, "blobcast-bench: bad value '%s' for %s (see --help)\n", argv[i], a);
            return 2;
        }
    }
    if (repeat < 0)
        repeat = quick ? 1 : 3;
    if (mc_max < 0)
        mc_max = quick ? 128 : 512;
    if (amb_max < 0)
        amb_max = quick ? 64 : 256;
    if (classic_max < 0)
        classic_max = quick ? 2000 : 20000;
    if (quick)
        budget = budget < 200 ? budget : 200;
    sw_config *cfgs = NULL;
    int ncfg = sw_configs_build(&cfgs, mc_max, amb_max);
    if (!scenes_arg)
        scenes_arg = quick ? "poster100@64x64,dambreak1k@64x48"
                           : "poster100@512x512,dambreak10k@384x288,dambreak100k@256x192";
    sw_scene *scenes = NULL;
    int nsc = 0;
    if (parse_scenes(scenes_arg, &scenes, &nsc) != 0)
        return 2;
    for (int s = 0; s < nsc; s++)
        if (size_w) {
            scenes[s].width = size_w;
            scenes[s].height = size_h;
        }
    if (list) {
        for (int s = 0; s < nsc; s++)
            for (int i = 0; i < ncfg; i++)
                printf("%s,%s,%s\n", scenes[s].name,
                       cfgs[i].field == RC_FIELD_CLASSIC ? "classic" : "bounded", cfgs[i].name);
        free(cfgs);
        free(scenes);
        return 0;
    }
    if (mkdir(out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "blobcast-bench: cannot create %s: %s\n", out_dir, strerror(errno));
        return 1;
    }

    /* load everything first: a bad file fails before minutes of work */
    rc_scene **sc = xcalloc((size_t)nsc, sizeof *sc);
    for (int s = 0; s < nsc; s++) {
        char err[512];
        sc[s] = rc_scene_create();
        if (rc_scene_load_nodes(sc[s], scenes[s].path, -1.0f, -1.0f, err, sizeof err) != 0) {
            fprintf(stderr, "blobcast-bench: %s\n", err);
            return 1;
        }
        if (!sc[s]->count) {
            fprintf(stderr, "blobcast-bench: %s: no nodes\n", scenes[s].path);
            return 1;
        }
    }

    glctx *ctx = NULL;
    char err[512];
    glctx_opts go = {.backend = GLCTX_EGL, .width = 64, .height = 64, .title = "blobcast-bench"};
    if (glctx_create(&ctx, &go, err, sizeof err) != 0) {
        fprintf(stderr, "blobcast-bench: no GL context: %s\n", err);
        return 1;
    }
    rc_renderer *rr = NULL;
    sw_gl gl = {0};
    if (rc_renderer_create(&rr, err, sizeof err) != 0) {
        fprintf(stderr, "blobcast-bench: ray caster: %s\n", err);
        return 1;
    }
    gl.r = rr;
    char machine[512];
    machine_line(machine, sizeof machine, ctx);

    char path[700];
    snprintf(path, sizeof path, "%s/sweep-data.csv", out_dir);
    FILE *csv = fopen(path, "w");
    if (!csv) {
        fprintf(stderr, "blobcast-bench: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    time_t now = time(NULL);
    char date[64];
    strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&now));
    fprintf(csv, "# blobcast-bench sweep, %s\n# machine: %s\n", date, machine);
    fprintf(csv,
            "# repeat %d, budget %d ms, full-max %d, brute-max %d, classic-max %d, amb-max %d, "
            "mc-max %d%s; ms_new: a new scene "
            "every frame; marching cubes rasterised on the CPU (rc_mesh_raster, 1 thread)\n",
            repeat, budget, full_max, brute_max, classic_max, amb_max, mc_max,
            quick ? ", quick" : "");
    sw_csv_header(csv);
    fflush(csv);

    sw_timing tm = {.repeat = repeat, .budget_ms = budget, .brute_max = (uint32_t)brute_max};
    sw_progress pg = {.total = nsc * (ncfg + 2), .tty = isatty(2), .last_pct = -1, .t0 = now_s()};
    sw_result **rows = xcalloc((size_t)nsc, sizeof *rows);
    int *nrows = xcalloc((size_t)nsc, sizeof *nrows);
    rc_scene *scene = rc_scene_create(), *twin = rc_scene_create();
    int failed = 0;
    for (int s = 0; s < nsc; s++) {
        rows[s] = xcalloc((size_t)ncfg, sizeof **rows);
        nrows[s] = ncfg;
        for (int fi = 0; fi < 2; fi++) {
            rc_field field = fi ? RC_FIELD_CLASSIC : RC_FIELD_BOUNDED;
            if (field == RC_FIELD_CLASSIC && sc[s]->count > (uint32_t)classic_max) {
                for (int i = 0; i < ncfg; i++) {
                    if (cfgs[i].field != field)
                        continue;
                    rows[s][i].cfg = &cfgs[i];
                    rows[s][i].status = 1;
                    snprintf(rows[s][i].reason, sizeof rows[s][i].reason,
                             "classic field skipped above %d nodes (--classic-max)", classic_max);
                    pg.done++;
                }
                pg.done++;
                continue;
            }
            scene_copy(scene, sc[s], field);
            scene_copy(twin, sc[s], field);
            gl.cached = NULL;
            rc_camera cam;
            memset(&cam, 0, sizeof cam);
            cam.width = scenes[s].width;
            cam.height = scenes[s].height;
            cam.fov_deg = 40;
            cam.up[1] = 1;
            /* one camera per scene for both fields: framed on the bounded field's bounds */
            rc_camera_frame_bounds(&cam, sc[s]->bounds_min, sc[s]->bounds_max);
            char what[128];
            snprintf(what, sizeof what, "%s %s reference", scenes[s].name,
                     fi ? "classic" : "bounded");
            progress(&pg, what);
            rc_cpuref_image *ref = rc_cpuref_image_create();
            rc_cpuref_opts ro = rc_cpuref_opts_default();
            int rc = rc_cpuref_render(scene, &cam, &ro, ref);
            pg.done++;
            if (rc != 0) {
                fprintf(stderr, "\nblobcast-bench: %s: reference failed (%d)\n", scenes[s].name,
                        rc);
                return 1;
            }
            for (int i = 0; i < ncfg; i++) {
                if (cfgs[i].field != field)
                    continue;
                sw_result *r = &rows[s][i];
                r->cfg = &cfgs[i];
                if (!cfgs[i].core && sc[s]->count > (uint32_t)full_max) {
                    r->status = 1;
                    snprintf(r->reason, sizeof r->reason,
                             "not a core configuration; scene above %d nodes (--full-max)",
                             full_max);
                    pg.done++;
                    continue;
                }
                snprintf(what, sizeof what, "%s %s %s", scenes[s].name, fi ? "classic" : "bounded",
                         cfgs[i].name);
                progress(&pg, what);
                if (cfgs[i].method == SW_RAYCAST)
                    sw_measure_raycast(&gl, scene, twin, &cam, ref, &tm, r);
                else
                    sw_measure_mcubes(scene, &cam, ref, &tm, r);
                failed += r->status < 0;
                pg.done++;
            }
            rc_cpuref_image_destroy(ref);
        }
        sw_pareto_mark(rows[s], nrows[s]);
        for (int i = 0; i < ncfg; i++)
            sw_csv_row(csv, &scenes[s], sc[s]->count, &rows[s][i]);
        fflush(csv);
    }
    pg.done = pg.total;
    progress(&pg, "done");
    if (fclose(csv) != 0) {
        fprintf(stderr, "blobcast-bench: cannot write %s\n", path);
        return 1;
    }

    snprintf(path, sizeof path, "%s/sweep-summary.txt", out_dir);
    FILE *sum = fopen(path, "w");
    if (!sum) {
        fprintf(stderr, "blobcast-bench: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    fprintf(sum, "# blobcast-bench sweep, %s\n# machine: %s\n", date, machine);
    sw_summary(sum, scenes, nsc, rows, nrows);
    fclose(sum);
    sw_summary(stdout, scenes, nsc, rows, nrows);

    int status = failed ? 1 : 0;
    if (failed)
        fprintf(stderr, "blobcast-bench: %d configuration(s) failed (see the CSV's reason)\n",
                failed);
    if (plot) {
        char title[700];
        snprintf(title, sizeof title, "blobcast: error against ms per frame (%s)", machine);
        for (char *c = title; *c; c++)
            if (*c == '"' || *c == '\\')
                *c = '\'';
        if (sw_plot(out_dir, scenes, nsc, rows, nrows, title, err, sizeof err) != 0) {
            fprintf(stderr, "blobcast-bench: chart: %s\n", err);
            status = 1;
        }
    }
    for (int s = 0; s < nsc; s++) {
        free(rows[s]);
        rc_scene_destroy(sc[s]);
    }
    free(rows);
    free(nrows);
    free(sc);
    rc_scene_destroy(scene);
    rc_scene_destroy(twin);
    free(scenes);
    free(cfgs);
    rc_renderer_destroy(rr);
    glctx_destroy(ctx);
    return status;
}
