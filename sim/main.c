/* main.c: blobcast-sim, the SPH simulator program: parses arguments, loads the scene, runs
 * the world and publishes frames (publish.c). The physics is in sph.c. */
#include "frame_fill.h"
#include "publish.h"
#include "scene.h"
#include "sph.h"

#include <cli.h>

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop_requested;

static void usage(FILE *out)
{
    fprintf(
        out,
        "usage: blobcast-sim [options]\n"
        "  --scene NAME|FILE     built-in scene (dambreak, drop, double-dambreak, poster) or a\n"
        "                        JSON scene file (default dambreak)\n"
        "  --ring NAME           publish frames into the shared-memory ring NAME (default\n"
        "                        \"default\")\n"
        "  --no-ring             do not publish into a ring\n"
        "  --record FILE         also record the frames into a dump FILE\n"
        "  --steps N             stop after N steps\n"
        "  --until SECONDS       stop at this simulated time (default: until Ctrl-C/SIGTERM)\n"
        "  --particles N         about N particles (default: the scene's)\n"
        "  --publish-hz F        publish F frames per simulated second (default: the scene's)\n"
        "  --publish-every K     publish every K-th step instead\n"
        "  --realtime            pace the simulation to the wall clock\n"
        "  --attr speed|density|pressure  the per-node attribute frames carry (default speed)\n"
        "  --seed S              seed of the initial jitter (default 1)\n"
        "  --neighbors flann|grid  neighbour search (default flann)\n"
        "  --stats FILE          write a CSV line of statistics per published frame\n"
        "  --threads N           worker threads (default: online CPUs)\n"
        "  --eos ideal|tait      equation of state (default: the scene's)\n"
        "  --model wcsph|muller  SPH model (default: the scene's, wcsph in the built-in ones)\n"
        "  --dt-max DT           cap on the time step in seconds (the CFL bound still rules)\n"
        "  --quiet               no progress line\n"
        "  --help                this text\n");
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int parse_u64(const char *s, unsigned long long *out)
{
    char *end;
    errno = 0;
    if (!s || !*s || *s == '-')
        return -1;
    *out = strtoull(s, &end, 10);
    return (errno || *end) ? -1 : 0;
}

static int parse_pos_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    if (!s || !*s)
        return -1;
    *out = strtod(s, &end);
    return (errno || *end || !isfinite(*out) || *out <= 0.0) ? -1 : 0;
}

typedef struct options {
    const char *scene, *ring, *record, *stats;
    unsigned long long steps, particles, seed, publish_every, threads;
    double until, publish_hz, dt_max;
    int realtime, quiet, have_eos, have_model;
    int attr; /* FRAME_ATTR_* */
    sph_eos eos;
    sph_model model;
    sph_nb_kind neighbors;
} options;

static int bad_arg(const char *opt, const char *val)
{
    fprintf(stderr, "blobcast-sim: bad value for %s: %s (see --help)\n", opt, val ? val : "(none)");
    return 1;
}

static int parse_args(int argc, char **argv, options *o)
{
    memset(o, 0, sizeof *o);
    o->scene = "dambreak";
    o->ring = "default";
    o->seed = 1;
    o->attr = FRAME_ATTR_SPEED;
    long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    o->threads = cpus > 0 ? (unsigned long long)cpus : 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEED_VALUE()                                                                               \
    do {                                                                                           \
        if (!v)                                                                                    \
            return bad_arg(a, NULL);                                                               \
        i++;                                                                                       \
    } while (0)
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            exit(CLI_EXIT_OK);
        } else if (!strcmp(a, "--scene")) {
            NEED_VALUE();
            o->scene = v;
        } else if (!strcmp(a, "--ring")) {
            NEED_VALUE();
            if (!ring_name_valid(v))
                return bad_arg(a, v);
            o->ring = v;
        } else if (!strcmp(a, "--no-ring")) {
            o->ring = NULL;
        } else if (!strcmp(a, "--record")) {
            NEED_VALUE();
            o->record = v;
        } else if (!strcmp(a, "--stats")) {
            NEED_VALUE();
            o->stats = v;
        } else if (!strcmp(a, "--steps")) {
            NEED_VALUE();
            if (parse_u64(v, &o->steps) || o->steps == 0)
                return bad_arg(a, v);
        } else if (!strcmp(a, "--until")) {
            NEED_VALUE();
            if (parse_pos_double(v, &o->until))
                return bad_arg(a, v);
        } else if (!strcmp(a, "--particles")) {
            NEED_VALUE();
            if (parse_u64(v, &o->particles) || o->particles == 0 || o->particles > 4000000)
                return bad_arg(a, v);
        } else if (!strcmp(a, "--publish-hz")) {
            NEED_VALUE();
            if (parse_pos_double(v, &o->publish_hz))
                return bad_arg(a, v);
        } else if (!strcmp(a, "--publish-every")) {
            NEED_VALUE();
            if (parse_u64(v, &o->publish_every) || o->publish_every == 0)
                return bad_arg(a, v);
        } else if (!strcmp(a, "--attr")) {
            NEED_VALUE();
            o->attr = frame_attr_parse(v);
            if (o->attr <= FRAME_ATTR_NONE)
                return bad_arg(a, v);
        } else if (!strcmp(a, "--realtime")) {
            o->realtime = 1;
        } else if (!strcmp(a, "--quiet")) {
            o->quiet = 1;
        } else if (!strcmp(a, "--seed")) {
            NEED_VALUE();
            if (parse_u64(v, &o->seed))
                return bad_arg(a, v);
        } else if (!strcmp(a, "--neighbors")) {
            NEED_VALUE();
            if (sph_nb_parse(v, &o->neighbors))
                return bad_arg(a, v);
        } else if (!strcmp(a, "--threads")) {
            NEED_VALUE();
            if (parse_u64(v, &o->threads) || o->threads == 0 || o->threads > 64)
                return bad_arg(a, v);
        } else if (!strcmp(a, "--eos")) {
            NEED_VALUE();
            if (sph_eos_parse(v, &o->eos))
                return bad_arg(a, v);
            o->have_eos = 1;
        } else if (!strcmp(a, "--model")) {
            NEED_VALUE();
            if (sph_model_parse(v, &o->model))
                return bad_arg(a, v);
            o->have_model = 1;
        } else if (!strcmp(a, "--dt-max")) {
            NEED_VALUE();
            if (parse_pos_double(v, &o->dt_max))
                return bad_arg(a, v);
        } else {
            fprintf(stderr, "blobcast-sim: unknown option %s (see --help)\n", a);
            return 1;
        }
#undef NEED_VALUE
    }
    if (o->steps && o->until > 0.0) {
        fprintf(stderr, "blobcast-sim: give --steps or --until, not both\n");
        return 1;
    }
    if (o->publish_hz > 0.0 && o->publish_every) {
        fprintf(stderr, "blobcast-sim: give --publish-hz or --publish-every, not both\n");
        return 1;
    }
    return 0;
}

static void stats_row(FILE *f, const sph_world *w, double wall, double sps)
{
    double rho_sum = 0.0;
    float rho_max = 0.0f;
    for (uint32_t i = 0; i < w->n; i++) {
        rho_sum += w->rho[i];
        if (w->rho[i] > rho_max)
            rho_max = w->rho[i];
    }
    fprintf(f, "%llu,%.6f,%.6g,%.3f,%.1f,%.4f,%.3f,%.3f,%.6g,%llu,%.6g,%llu,%u\n",
            (unsigned long long)w->step, w->time, (double)w->last_dt, wall, sps,
            (double)sph_world_max_speed(w), rho_sum / w->n, (double)rho_max,
            sph_world_kinetic_energy(w), (unsigned long long)w->timing.rebuilds,
            sph_world_energy(w), (unsigned long long)w->guard_hits, w->nb);
}

int main(int argc, char **argv)
{
    options o;
    if (parse_args(argc, argv, &o))
        return CLI_EXIT_USAGE;
    char err[512];
    static sph_scene scene;
    if (sph_scene_load(&scene, o.scene, err, sizeof err)) {
        fprintf(stderr, "blobcast-sim: %s\n", err);
        return 1;
    }
    if (o.have_eos)
        scene.eos = o.eos;
    if (o.dt_max > 0.0)
        scene.dt_max = (float)o.dt_max;
    if (o.have_model)
        scene.model = o.model;
    sph_world_def def = {0};
    def.threads = (int)o.threads;
    def.neighbors = o.neighbors;
    sph_scene_opts so = {.particles = (uint32_t)o.particles,
                         .seed = o.seed,
                         .threads = (int)o.threads,
                         .neighbors = o.neighbors};
    sph_world *w = NULL;
    int rc = sph_scene_world(&scene, &so, &w, err, sizeof err);
    if (rc) {
        fprintf(stderr, "blobcast-sim: %s\n", err);
        return 1;
    }

    double hz = o.publish_hz > 0.0 ? o.publish_hz : 0.0;
    unsigned long long every = o.publish_every;
    if (hz == 0.0 && every == 0) {
        hz = scene.publish_hz;
        every = scene.publish_every;
    }

    dump_meta meta;
    memset(&meta, 0, sizeof meta);
    meta.frame_version = FRAME_VERSION;
    meta.ring_abi = RING_ABI_MAJOR;
    snprintf(meta.producer, sizeof meta.producer, "blobcast-sim 0.1");
    snprintf(meta.scene, sizeof meta.scene, "%s", scene.name);
    sph_frame_params(w->params.spacing, &meta.radius, &meta.threshold);
    snprintf(meta.params, sizeof meta.params,
             "particles=%u\nspacing=%g\nh=%g\nrest_density=%g\neos=%s\nsound_speed=%g\n"
             "viscosity=%g\nsurface_tension=%g\nneighbors=%s\nthreads=%d\nseed=%llu\n"
             "publish_hz=%g\npublish_every=%llu\n",
             w->n, (double)w->params.spacing, (double)w->params.h, (double)w->params.rest_density,
             sph_eos_name(w->params.eos), (double)w->params.sound_speed,
             (double)w->params.viscosity, (double)w->params.surface_tension,
             sph_nb_name(o.neighbors), def.threads, o.seed, hz, every);

    sph_publisher *pub = NULL;
    if (o.ring || o.record) {
        rc = sph_publisher_create(&pub, o.ring, o.record, &meta, w->n);
        if (rc) {
            fprintf(stderr, "blobcast-sim: cannot open %s %s: %s\n",
                    o.record && !o.ring ? "recording" : "ring",
                    o.record && !o.ring ? o.record : o.ring, sph_publisher_strerror(rc));
            sph_world_destroy(w);
            return CLI_EXIT_RUNTIME;
        }
        sph_publisher_set_attr(pub, (uint32_t)o.attr);
    }
    FILE *stats = NULL;
    if (o.stats) {
        stats = fopen(o.stats, "w");
        if (!stats) {
            fprintf(stderr, "blobcast-sim: cannot write %s: %s\n", o.stats, strerror(errno));
            sph_publisher_close(pub);
            sph_world_destroy(w);
            return CLI_EXIT_RUNTIME;
        }
        fprintf(stats, "step,time,dt,wall_s,steps_per_s,max_speed,mean_density,max_density,"
                       "kinetic_energy,rebuilds,total_energy,guard_hits,boundary_particles\n");
    }

    cli_catch_stop(&stop_requested);

    if (!o.quiet)
        fprintf(stderr,
                "blobcast-sim: scene %s, %s model, %u particles (+ %u wall), spacing %.4g m, "
                "h %.4g m, c %.3g m/s, %s EOS, %s neighbours, %d threads\n",
                scene.name, sph_model_name(w->params.model), w->n, w->nb, (double)w->params.spacing,
                (double)w->params.h, (double)w->params.sound_speed, sph_eos_name(w->params.eos),
                sph_nb_name(o.neighbors), def.threads);

    int status = 0;
    double wall0 = wall_now(), last_progress = wall0;
    uint64_t steps_at_progress = 0;
    double sps = 0.0;
    double next_pub = 0.0;
    int warned_dt = 0, warned_slow = 0;
    int tty = isatty(2);
    for (int first = 1;; first = 0) {
        int due = 0;
        if (first)
            due = 1;
        else if (every)
            due = w->step % every == 0;
        else if (w->time + 1e-12 >= next_pub)
            due = 1;
        if (due) {
            if (!every) {
                next_pub += 1.0 / hz;
                if (next_pub < w->time)
                    next_pub = w->time + 1.0 / hz;
            }
            if (pub) {
                uint32_t bad = 0;
                rc = sph_publisher_publish(pub, w, &bad);
                if (rc) {
                    if (sph_publisher_frame_error(rc))
                        fprintf(stderr,
                                "\nblobcast-sim: frame at step %llu not published: %s "
                                "(node %u)\n",
                                (unsigned long long)w->step, sph_publisher_strerror(rc), bad);
                    else
                        fprintf(stderr, "\nblobcast-sim: publishing failed at step %llu: %s\n",
                                (unsigned long long)w->step, sph_publisher_strerror(rc));
                    status = CLI_EXIT_RUNTIME;
                    break;
                }
            }
            if (stats)
                stats_row(stats, w, wall_now() - wall0, sps);
            if (o.realtime) {
                double ahead = w->time - (wall_now() - wall0);
                if (ahead > 0.0) {
                    struct timespec ts = {(time_t)ahead, (long)((ahead - floor(ahead)) * 1e9)};
                    nanosleep(&ts, NULL);
                }
            }
        }
        if (stop_requested)
            break;
        if (o.steps && w->step >= o.steps)
            break;
        if (o.until > 0.0 && w->time >= o.until)
            break;
        sph_blowup bu;
        rc = sph_world_step(w, &bu);
        if (rc == SPH_E_BLOWUP) {
            fprintf(stderr,
                    "\nblobcast-sim: blow-up at step %llu (t = %.6f s): particle %u: %s "
                    "(value %g, at %g %g %g); stopping\n",
                    (unsigned long long)bu.step, w->time, bu.particle, sph_blowup_name(bu.kind),
                    (double)bu.value, (double)bu.pos[0], (double)bu.pos[1], (double)bu.pos[2]);
            status = CLI_EXIT_RUNTIME;
            break;
        } else if (rc) {
            fprintf(stderr, "\nblobcast-sim: step %llu failed: %s\n", (unsigned long long)w->step,
                    sph_strerror(rc));
            status = CLI_EXIT_RUNTIME;
            break;
        }
        if (w->dt_clamped && !warned_dt) {
            warned_dt = 1;
            fprintf(stderr,
                    "%sblobcast-sim: warning: --dt-max %g s exceeds the stability (CFL) limit "
                    "%.3g s; the step is clamped to the limit\n",
                    o.quiet ? "" : "\n", (double)w->params.dt_max, (double)w->last_dt_cfl);
        }
        double now = wall_now();
        if (now - last_progress >= 0.5) {
            sps = (double)(w->step - steps_at_progress) / (now - last_progress);
            steps_at_progress = w->step;
            last_progress = now;
            double frac = o.steps   ? (double)w->step / (double)o.steps
                          : o.until ? w->time / o.until
                                    : -1.0;
            char eta[64] = "";
            if (frac > 0.0 && frac < 1.0)
                snprintf(eta, sizeof eta, "  %.0f %% done, ETA %.0f s", 100.0 * frac,
                         (now - wall0) * (1.0 - frac) / frac);
            if (!o.quiet && !o.realtime)
                fprintf(stderr, "%sstep %llu  t = %.4f s  %.1f steps/s  %u particles%s%s",
                        tty ? "\r" : "", (unsigned long long)w->step, w->time, sps, w->n, eta,
                        tty ? "   " : "\n");
            /* --realtime cannot keep up when the simulated clock falls behind the wall's. */
            double ratio = w->time / (now - wall0);
            if (o.realtime && now - wall0 > 2.0 && ratio < 0.9 && !warned_slow) {
                warned_slow = 1;
                fprintf(stderr,
                        "blobcast-sim: warning: --realtime cannot keep up: simulating %.2f s per "
                        "wall-clock second (try fewer --particles)\n",
                        ratio);
            }
        }
    }
    double wall = wall_now() - wall0;
    if (!o.quiet)
        fprintf(stderr,
                "%sblobcast-sim: %llu steps, t = %.4f s, %.1f steps/s, %llu frames, guard %llu%s\n",
                tty ? "\n" : "", (unsigned long long)w->step, w->time,
                wall > 0 ? (double)w->step / wall : 0.0,
                (unsigned long long)(pub ? sph_publisher_published(pub) : 0),
                (unsigned long long)w->guard_hits, stop_requested ? " (interrupted)" : "");
    if (stats)
        fclose(stats);
    rc = sph_publisher_close(pub);
    if (rc) {
        fprintf(stderr, "blobcast-sim: closing the recording failed: %s\n",
                sph_publisher_strerror(rc));
        if (!status)
            status = CLI_EXIT_RUNTIME;
    }
    sph_world_destroy(w);
    return status;
}
