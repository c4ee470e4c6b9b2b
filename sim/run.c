/* run.c: the simulator's run loop (see run.h): publish schedule, pacing, progress, stats. */
#include "run.h"

#include "bc_clock.h"
#include "wall_clock.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

sim_run_config sim_run_config_default(void)
{
    sim_run_config c;
    memset(&c, 0, sizeof c);
    c.publish_every = 1;
    return c;
}

static void stats_header(FILE *f)
{
    fprintf(f, "step,time,dt,wall_s,steps_per_s,max_speed,mean_density,max_density,"
               "kinetic_energy,rebuilds,total_energy,guard_hits,boundary_particles,"
               "guard_particles,guard_xmin,guard_xmax,guard_ymin,guard_ymax,guard_zmin,"
               "guard_zmax,guard_obstacle\n");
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
    fprintf(f, "%llu,%.6f,%.6g,%.3f,%.1f,%.4f,%.3f,%.3f,%.6g,%llu,%.6g,%llu,%u,%u",
            (unsigned long long)w->step, w->time, (double)w->last_dt, wall, sps,
            (double)sph_world_max_speed(w), rho_sum / w->n, (double)rho_max,
            sph_world_kinetic_energy(w), (unsigned long long)w->timing.rebuilds,
            sph_world_energy(w), (unsigned long long)w->guard_hits, w->nb, w->guard_particles);
    for (int k = 0; k < SPH_GUARD_FACES; k++)
        fprintf(f, ",%llu", (unsigned long long)w->guard_face[k]);
    fputc('\n', f);
}

/* The loop's state between steps. */
typedef struct run_state {
    double wall0, last_progress, sps, next_pub;
    uint64_t steps_at_progress;
    int warned_dt, warned_slow, tty;
    sim_wall_clock wall; /* cfg->publish_wall_hz > 0 */
} run_state;

/* Whether a frame is due now (the first state always is); advances the publish clock. */
static int publish_due(const sph_world *w, const sim_run_config *cfg, run_state *s, int first)
{
    uint64_t every = cfg->publish_every;
    if (cfg->publish_wall_hz > 0.0)
        return sim_wall_clock_due(&s->wall, w->step, bc_clock_s(CLOCK_MONOTONIC)) || first;
    int due = first || (every ? w->step % every == 0 : w->time + 1e-12 >= s->next_pub);
    if (due && !every) {
        s->next_pub += 1.0 / cfg->publish_hz;
        if (s->next_pub < w->time)
            s->next_pub = w->time + 1.0 / cfg->publish_hz;
    }
    return due;
}

/* Publishes, writes the stats row and, with --realtime, sleeps until the wall clock catches up
 * with the simulated one. */
static int publish_frame(sph_world *w, sph_publisher *pub, const sim_run_config *cfg, run_state *s,
                         sim_run_result *res)
{
    if (pub) {
        int rc = sph_publisher_publish(pub, w, &res->bad_node);
        if (rc) {
            res->failure = SIM_RUN_FAIL_PUBLISH;
            return rc;
        }
    }
    if (cfg->stats)
        stats_row(cfg->stats, w, bc_clock_s(CLOCK_MONOTONIC) - s->wall0, s->sps);
    if (cfg->realtime) {
        double ahead = w->time - (bc_clock_s(CLOCK_MONOTONIC) - s->wall0);
        if (ahead > 0.0) {
            struct timespec ts = {(time_t)ahead, (long)((ahead - floor(ahead)) * 1e9)};
            nanosleep(&ts, NULL);
        }
    }
    return 0;
}

/* The progress line (twice a second, with % done and ETA when the end is known) and the
 * warning that --realtime falls behind. */
static void progress(const sph_world *w, const sim_run_config *cfg, run_state *s)
{
    double now = bc_clock_s(CLOCK_MONOTONIC);
    if (now - s->last_progress < 0.5)
        return;
    s->sps = (double)(w->step - s->steps_at_progress) / (now - s->last_progress);
    s->steps_at_progress = w->step;
    s->last_progress = now;
    double frac = cfg->steps   ? (double)w->step / (double)cfg->steps
                  : cfg->until ? w->time / cfg->until
                               : -1.0;
    char eta[64] = "";
    if (frac > 0.0 && frac < 1.0)
        snprintf(eta, sizeof eta, "  %.0f %% done, ETA %.0f s", 100.0 * frac,
                 (now - s->wall0) * (1.0 - frac) / frac);
    if (!cfg->quiet && !cfg->realtime)
        fprintf(stderr, "%sstep %llu  t = %.4f s  %.1f steps/s  %u particles%s%s",
                s->tty ? "\r" : "", (unsigned long long)w->step, w->time, s->sps, w->n, eta,
                s->tty ? "   " : "\n");
    /* --realtime cannot keep up when the simulated clock falls behind the wall's. */
    double ratio = w->time / (now - s->wall0);
    if (cfg->realtime && now - s->wall0 > 2.0 && ratio < 0.9 && !s->warned_slow) {
        s->warned_slow = 1;
        fprintf(stderr,
                "blobcast-sim: warning: --realtime cannot keep up: simulating %.2f s per "
                "wall-clock second (try fewer --particles)\n",
                ratio);
    }
}

/* One step; warns once when --dt-max is clamped to the CFL limit. */
static int step_once(sph_world *w, const sim_run_config *cfg, run_state *s, sim_run_result *res)
{
    int rc = sph_world_step(w, &res->blowup);
    if (rc) {
        res->failure = rc == SPH_E_BLOWUP ? SIM_RUN_FAIL_BLOWUP : SIM_RUN_FAIL_STEP;
        return rc;
    }
    if (w->dt_clamped && !s->warned_dt) {
        s->warned_dt = 1;
        fprintf(stderr,
                "%sblobcast-sim: warning: --dt-max %g s exceeds the stability (CFL) limit "
                "%.3g s; the step is clamped to the limit\n",
                cfg->quiet ? "" : "\n", (double)w->params.dt_max, (double)w->last_dt_cfl);
    }
    return 0;
}

static int stop_now(const sph_world *w, const sim_run_config *cfg)
{
    return (cfg->stop && *cfg->stop) || (cfg->steps && w->step >= cfg->steps) ||
           (cfg->until > 0.0 && w->time >= cfg->until);
}

int sim_run(sph_world *w, sph_publisher *pub, const sim_run_config *cfg, sim_run_result *res)
{
    memset(res, 0, sizeof *res);
    run_state s;
    memset(&s, 0, sizeof s);
    s.tty = isatty(2);
    if (cfg->stats)
        stats_header(cfg->stats);
    s.wall0 = s.last_progress = bc_clock_s(CLOCK_MONOTONIC);
    if (cfg->publish_wall_hz > 0.0)
        sim_wall_clock_init(&s.wall, cfg->publish_wall_hz, cfg->publish_every);
    int rc = 0;
    for (int first = 1;; first = 0) {
        if (publish_due(w, cfg, &s, first) && (rc = publish_frame(w, pub, cfg, &s, res)))
            break;
        if (stop_now(w, cfg))
            break;
        if ((rc = step_once(w, cfg, &s, res)))
            break;
        sph_publisher_heartbeat(pub); /* readers: working, even when no frame is due */
        progress(w, cfg, &s);
    }
    /* the frame a publishing thread has in flight: out before the counts are read, and its
     * error reported unless an earlier one ended the run */
    uint32_t bad = 0;
    int frc = pub ? sph_publisher_flush(pub, &bad) : 0;
    if (!rc && frc) {
        rc = frc;
        res->failure = SIM_RUN_FAIL_PUBLISH;
        res->bad_node = bad;
    }
    if (rc) {
        res->code = rc;
        res->step = res->failure == SIM_RUN_FAIL_PUBLISH ? sph_publisher_failed_step(pub) : w->step;
    }
    res->interrupted = cfg->stop && *cfg->stop;
    res->wall_s = bc_clock_s(CLOCK_MONOTONIC) - s.wall0;
    return rc;
}

void sim_run_print_summary(const sph_world *w, const sph_publisher *pub, const sim_run_config *cfg,
                           const sim_run_result *res)
{
    if (cfg->quiet)
        return;
    double wall = res->wall_s;
    /* Where the guard acted, when it did: "guard 12 (3 particles; x+ 10, z- 2)". */
    char where[256] = "";
    if (w->guard_hits) {
        int len = snprintf(where, sizeof where, " (%u particles;", w->guard_particles);
        const char *sep = " ";
        for (int k = 0; k < SPH_GUARD_FACES && len > 0 && (size_t)len < sizeof where; k++)
            if (w->guard_face[k]) {
                len += snprintf(where + len, sizeof where - (size_t)len, "%s%s %llu", sep,
                                sph_guard_face_name((sph_guard_face)k),
                                (unsigned long long)w->guard_face[k]);
                sep = ", ";
            }
        if (len > 0 && (size_t)len < sizeof where - 1)
            snprintf(where + len, sizeof where - (size_t)len, ")");
    }
    fprintf(stderr,
            "%sblobcast-sim: %llu steps, t = %.4f s, %.1f steps/s, %llu frames, guard %llu%s%s\n",
            isatty(2) ? "\n" : "", (unsigned long long)w->step, w->time,
            wall > 0 ? (double)w->step / wall : 0.0,
            (unsigned long long)(pub ? sph_publisher_published(pub) : 0),
            (unsigned long long)w->guard_hits, where, res->interrupted ? " (interrupted)" : "");
}
