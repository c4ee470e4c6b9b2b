/* validate_spheric.c: SPHERIC Test 2 for blobcast-bench-validate (validate_spheric.h).
 *
 * Each resolution runs the built-in scene "spheric2" (sim/scenes/spheric2.json) from rest and
 * samples the twelve instruments every millisecond of simulated time (the experiment's rate)
 * with the gauges of sim/probes.h: H1-H4 as sph_probe_height on the tank's centre line, P1-P8
 * as sph_probe_pressure on the box's front face (normal +x, towards the water) and top
 * (normal +y). It writes DIR/spheric2-N.csv (t, P1..P8, H1..H4, and U1: the fluid's speed
 * toward the face at P1's point, sph_probe_speed_in, not compared), then compares each signal
 * with the experiment on a common 1 ms grid over [0, min(t_end, 6)] s, both linearly
 * interpolated and neither filtered:
 *   RMS       sqrt(mean (sim - exp)^2), in Pa or m;
 *   NRMSE     RMS / the experiment's largest value over the window;
 *   peak      the largest value over the window and its time;
 *   arrival   the first time the signal exceeds 0.02 m (heights) or 1000 Pa (pressures);
 *             none for H4, in the reservoir, which starts wet;
 * and P1's first peak (the largest value before 1 s, the impact on the front face), as sampled
 * and as the experiment's 1 kHz record would hold it (each sample the mean of the simulated
 * signal over its 1 ms interval: SAMPLE_INTERVAL). The study's knobs (apply_knobs), a sensor
 * point other than s/2 off the face (probe_offset) and a scaled sound speed (sound_factor)
 * are for the measurements of docs/validation-spheric2.md; the defaults change nothing. The
 * goals of issue 22 are printed as met or not met: H2's NRMSE <= 10 %, P1's first peak within
 * 20 % of the experiment's value and 5 % of its time. DIR/spheric2-metrics.csv holds every
 * number, DIR/spheric2.png the time histories and DIR/spheric2-impact.png the first 0.3-1 s. */
#include "validate_spheric.h"

#include "bc_clock.h"
#include "probes.h"
#include "scene.h"
#include "sph.h"
#include "xalloc.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define NSIG 12 /* P1..P8, H1..H4: the data file's and the CSV's column order after t */
static const char *sig_name[NSIG] = {"P1", "P2", "P3", "P4", "P5", "P6",
                                     "P7", "P8", "H1", "H2", "H3", "H4"};

/* The instruments (SPHERIC Test 2's description, figures 6 and 7), in the scene's axes: x along
 * the tank from the wall behind the box, y up, z across. */
static const float box_front_x = 0.8245f, box_top_y = 0.161f, sensor_z = 0.2985f + 0.176f;
static const float sensor_offsets[4] = {0.021f, 0.061f, 0.101f, 0.141f};
static const float gauge_x[4] = {0.496f, 0.992f, 1.488f, 2.638f}, gauge_z = 0.5f;

typedef struct series {
    int count, cap;
    double *t;
    float *v; /* NSIG per sample */
} series;

static FILE *summary_f;

static void say(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void say(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    if (summary_f) {
        va_start(ap, fmt);
        vfprintf(summary_f, fmt, ap);
        va_end(ap);
        fflush(summary_f);
    }
    fflush(stdout);
}

static const char *loadavg(void)
{
    static char out[64];
    char a[16], b[16], c[16];
    FILE *f = fopen("/proc/loadavg", "r");
    int ok = f && fscanf(f, "%15s %15s %15s", a, b, c) == 3;
    if (f)
        fclose(f);
    snprintf(out, sizeof out, "%s %s %s", ok ? a : "?", ok ? b : "?", ok ? c : "?");
    return out;
}

static void series_push(series *s, double t, const float *v)
{
    if (s->count == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 1024;
        s->t = xrealloc(s->t, (size_t)s->cap * sizeof *s->t);
        s->v = xrealloc(s->v, (size_t)s->cap * NSIG * sizeof *s->v);
    }
    s->t[s->count] = t;
    memcpy(s->v + (size_t)s->count * NSIG, v, NSIG * sizeof *v);
    s->count++;
}

static void series_free(series *s)
{
    free(s->t);
    free(s->v);
    memset(s, 0, sizeof *s);
}

/* Rows "t P1..P8 H1..H4" (space or comma separated, '#' comments). 0, or -1 (printed). A row
 * at the time of the row before it is skipped: CSVs written before the sampler took one row per
 * state repeat a state wherever a step crossed two 1 ms marks, and a zero-length interval
 * would make series_at divide by 0. */
static int series_read(const char *path, series *s)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        perror(path);
        return -1;
    }
    char line[1024];
    int lineno = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (line[0] == '#' || line[0] == '\n' || line[0] == 't')
            continue;
        for (char *c = line; *c; c++)
            if (*c == ',')
                *c = ' ';
        double t;
        float v[NSIG];
        char *p = line, *end;
        t = strtod(p, &end);
        int ok = end != p;
        for (int k = 0; k < NSIG && ok; k++) {
            p = end;
            v[k] = strtof(p, &end);
            ok = end != p;
        }
        if (!ok) {
            fprintf(stderr, "%s:%d: expected 13 numbers (t, P1..P8, H1..H4)\n", path, lineno);
            fclose(f);
            return -1;
        }
        if (!s->count || t > s->t[s->count - 1])
            series_push(s, t, v);
    }
    fclose(f);
    if (s->count < 2) {
        fprintf(stderr, "%s: no data\n", path);
        return -1;
    }
    return 0;
}

/* Signal k at time t, linear between samples (held at the ends). */
static double series_at(const series *s, int k, double t, int *cursor)
{
    int i = *cursor;
    while (i + 1 < s->count && s->t[i + 1] < t)
        i++;
    while (i > 0 && s->t[i] > t)
        i--;
    *cursor = i;
    if (t <= s->t[0])
        return s->v[k];
    if (i + 1 >= s->count)
        return s->v[(size_t)(s->count - 1) * NSIG + k];
    double f = (t - s->t[i]) / (s->t[i + 1] - s->t[i]);
    return (1 - f) * s->v[(size_t)i * NSIG + k] + f * s->v[(size_t)(i + 1) * NSIG + k];
}

static void sample(const sph_world *w, float off, float *v)
{
    const float nx[3] = {1, 0, 0}, ny[3] = {0, 1, 0};
    for (int k = 0; k < 4; k++) {
        float front[3] = {box_front_x, sensor_offsets[k], sensor_z};
        float top[3] = {box_front_x - sensor_offsets[k], box_top_y, sensor_z};
        v[k] = sph_probe_pressure_off(w, front, nx, off, NULL);
        v[4 + k] = sph_probe_pressure_off(w, top, ny, off, NULL);
        v[8 + k] = sph_probe_height(w, gauge_x[k], gauge_z);
    }
}

/* The options' knobs, then c times o->sound_factor: the start's hydrostatic densities are
 * rescaled so they still give the same pressures (the EOS's stiffness goes as c^2: ideal
 * rho - rho0 = p / c^2, Tait (rho / rho0)^gamma - 1 = gamma p / (rho0 c^2)). */
static float *tweak_rho; /* the rescaled densities, freed once the world is made */
static void spheric_tweak(sph_world_def *def, void *ctx)
{
    const spheric2_opts *o = ctx;
    if (o->tweak)
        o->tweak(def, o->tweak_ctx);
    if (!(o->sound_factor > 0.0f) || o->sound_factor == 1.0f)
        return;
    const float f2 = o->sound_factor * o->sound_factor, rho0 = def->params.rest_density;
    def->params.sound_speed *= o->sound_factor;
    if (!def->densities)
        return;
    const float gam = def->params.tait_gamma;
    tweak_rho = xmalloc(def->count * sizeof *tweak_rho);
    for (uint32_t i = 0; i < def->count; i++) {
        float r = def->densities[i];
        tweak_rho[i] = def->params.eos == SPH_EOS_IDEAL
                           ? rho0 + (r - rho0) / f2
                           : rho0 * powf(1.0f + (powf(r / rho0, gam) - 1.0f) / f2, 1.0f / gam);
    }
    def->densities = tweak_rho;
}

/* One resolution from rest to t_end, sampled every millisecond into s and the CSV. */
static int run_one(const spheric2_opts *o, uint32_t count, const char *csv_path, series *s)
{
    sph_scene sc;
    char err[512];
    if (sph_scene_load(&sc, "spheric2", err, sizeof err)) {
        fprintf(stderr, "spheric2: %s\n", err);
        return -1;
    }
    const double t_end = o->t_end;
    const float off = o->probe_offset > 0.0f ? o->probe_offset : 0.5f;
    sph_scene_opts so = {.particles = count,
                         .seed = o->seed ? o->seed : 1,
                         .threads = 2,
                         .neighbors = SPH_NB_GRID,
                         .tweak = spheric_tweak,
                         .tweak_ctx = (void *)o};
    sph_world *w = NULL;
    int wrc = sph_scene_world(&sc, &so, &w, err, sizeof err);
    free(tweak_rho); /* the world holds its own copy */
    tweak_rho = NULL;
    if (wrc) {
        fprintf(stderr, "spheric2: %s\n", err);
        return -1;
    }
    FILE *csv = fopen(csv_path, "w");
    if (!csv) {
        perror(csv_path);
        sph_world_destroy(w);
        return -1;
    }
    fprintf(csv,
            "# blobcast-bench-validate --only spheric2: scene spheric2, %u fluid + %u boundary "
            "particles, spacing %.4f m, h %.4f m, c %.1f m/s, %s %.3f, delta %.2f, %s, "
            "wall rules %u, laminar mu %g Pa s, pressure %.2f s off the face\n"
            "t,P1,P2,P3,P4,P5,P6,P7,P8,H1,H2,H3,H4,U1\n",
            w->n, w->nb, (double)w->params.spacing, (double)w->params.h,
            (double)w->params.sound_speed,
            w->params.dissipation == SPH_DISSIPATION_RIEMANN ? "riemann eta" : "alpha",
            (double)(w->params.dissipation == SPH_DISSIPATION_RIEMANN ? w->params.riemann_eta
                                                                      : w->params.alpha),
            (double)w->params.delta, sph_integrator_name(w->params.integrator),
            (unsigned)w->params.wall_rules, (double)w->params.viscosity, (double)off);
    say("spheric2 %u: %u fluid + %u boundary particles, s = %.4f m, wall rules %u, wall model nu "
        "%g, load %s\n",
        count, w->n, w->nb, (double)w->params.spacing, (unsigned)w->params.wall_rules,
        (double)w->params.wall_nu, loadavg());
    double wall0 = bc_clock_s(CLOCK_MONOTONIC), cpu0 = bc_clock_s(CLOCK_PROCESS_CPUTIME_ID);
    double next = 0.0, next_report = 0.5;
    int rc = 0;
    float v[NSIG];
    for (;;) {
        /* one row per state: a step longer than 1 ms crosses several marks, and the state
         * there is the same for all of them */
        if (w->time >= next - 1e-9) {
            sample(w, off, v);
            series_push(s, w->time, v);
            fprintf(csv, "%.5f", w->time);
            for (int k = 0; k < NSIG; k++)
                fprintf(csv, k < 8 ? ",%.1f" : ",%.4f", (double)v[k]);
            /* U1: the fluid's speed toward the face at P1's point (not compared: no data) */
            const float p1[3] = {box_front_x, sensor_offsets[0], sensor_z}, nx[3] = {1, 0, 0};
            fprintf(csv, ",%.4f\n", (double)sph_probe_speed_in(w, p1, nx, off));
            while (w->time >= next - 1e-9)
                next += 1e-3;
        }
        if (w->time >= t_end)
            break;
        sph_blowup bu;
        rc = sph_world_step(w, &bu);
        if (rc) {
            say("spheric2 %u: %s at t = %.3f s (particle %u, %s)\n", count, sph_strerror(rc),
                w->time, bu.particle, sph_blowup_name(bu.kind));
            break;
        }
        if (w->time >= next_report) {
            say("spheric2 %u: t = %.2f s, %llu steps, %.0f s wall, %.0f s CPU, load %s\n", count,
                w->time, (unsigned long long)w->step, bc_clock_s(CLOCK_MONOTONIC) - wall0,
                bc_clock_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0, loadavg());
            next_report += 0.5;
            fflush(csv); /* a run stopped early keeps what it measured */
        }
    }
    say("spheric2 %u: done, %llu steps, guard hits %llu, %.0f s wall, %.0f s CPU\n", count,
        (unsigned long long)w->step, (unsigned long long)w->guard_hits,
        bc_clock_s(CLOCK_MONOTONIC) - wall0, bc_clock_s(CLOCK_PROCESS_CPUTIME_ID) - cpu0);
    fclose(csv);
    sph_world_destroy(w);
    return rc ? -1 : 0;
}

typedef struct metrics {
    double rms, nrmse, peak_sim, t_peak_sim, peak_exp, t_peak_exp, arr_sim, arr_exp;
} metrics;

/* The experiment's sample interval (s): its data are 1 kHz records (the data file's header). */
#define SAMPLE_INTERVAL 1e-3

/* Signal k of sim at t, linear between its samples, or (win > 0) the mean of that over the
 * window [t - win/2, t + win/2] (the trapezoid rule on 10 sub-intervals). */
static double sim_at(const series *sim, int k, double t, double win, int *cursor)
{
    if (!(win > 0.0))
        return series_at(sim, k, t, cursor);
    double sum = 0.0;
    for (int q = 0; q <= 10; q++)
        sum +=
            (q == 0 || q == 10 ? 0.5 : 1.0) * series_at(sim, k, t + win * (q / 10.0 - 0.5), cursor);
    return sum / 10.0;
}

/* Signal k of sim against exp on a 1 ms grid over [t0, t1]; the arrival threshold thr (0 for
 * none); the simulated signal averaged over win seconds (0: as sampled). */
static metrics compare(const series *sim, const series *ex, int k, double t0, double t1, double thr,
                       double win)
{
    metrics m = {0, 0, -INFINITY, 0, -INFINITY, 0, NAN, NAN};
    int cs = 0, ce = 0, n = 0;
    double sum2 = 0.0;
    for (double t = t0; t <= t1 + 1e-9; t += 1e-3) {
        double a = sim_at(sim, k, t, win, &cs), b = series_at(ex, k, t, &ce);
        sum2 += (a - b) * (a - b);
        n++;
        if (a > m.peak_sim) {
            m.peak_sim = a;
            m.t_peak_sim = t;
        }
        if (b > m.peak_exp) {
            m.peak_exp = b;
            m.t_peak_exp = t;
        }
        if (thr > 0 && isnan(m.arr_sim) && a > thr)
            m.arr_sim = t;
        if (thr > 0 && isnan(m.arr_exp) && b > thr)
            m.arr_exp = t;
    }
    m.rms = sqrt(sum2 / (n ? n : 1));
    m.nrmse = m.peak_exp > 0 ? m.rms / m.peak_exp : NAN;
    return m;
}

/* The twelve histories over 0-6 s (spheric2.png), and the impact on the front face,
 * 0.3-1.0 s, with H2 and H3 (spheric2-impact.png). */
static void chart(const spheric2_opts *o, const char *const *csvs, int n)
{
    FILE *g = popen("gnuplot", "w");
    if (!g) {
        say("spheric2: cannot run gnuplot, no chart\n");
        return;
    }
    for (int pass = 0; pass < 2; pass++) {
        static const int all[NSIG] = {8, 9, 10, 11, 0, 1, 2, 3, 4, 5, 6, 7}; /* heights first */
        static const int impact[6] = {9, 10, 0, 1, 2, 3};
        const int *order = pass ? impact : all;
        int np = pass ? 6 : NSIG;
        fprintf(g,
                "set terminal pngcairo size %s font ',9'\n"
                "set output '%s/spheric2%s.png'\n"
                "set datafile separator ','\nset grid\nset xrange [%s]\nset xlabel 't (s)'\n"
                "set multiplot layout %s title 'SPHERIC Test 2 (Kleefsman et al. 2005)%s: "
                "experiment (black) and blobcast-sim by fluid particle count'\n",
                pass ? "1500,850" : "1500,1250", o->out_dir, pass ? "-impact" : "",
                pass ? "0.3:1.0" : "0:6", pass ? "2,3" : "4,3",
                pass ? ", the impact on the box" : "");
        for (int p = 0; p < np; p++) {
            int k = order[p];
            fprintf(g, "set title '%s'\nset ylabel '%s'\n", sig_name[k],
                    k < 8 ? "p (Pa)" : "h (m)");
            fprintf(g, "set key %s font ',8'\n", p == 0 ? "top left" : "off");
            fprintf(g,
                    "plot '< grep -v ^# %s | tr -s \" \" ,' using 1:%d with lines lc 'black' "
                    "lw 1 title 'experiment'",
                    o->data_path, k + 2);
            for (int r = 0; r < n; r++)
                fprintf(g, ", '%s' using 1:%d with lines lw 1.2 title '%u'", csvs[r], k + 2,
                        o->counts[r]);
            fprintf(g, "\n");
        }
        fprintf(g, "unset multiplot\n");
    }
    if (pclose(g) != 0)
        say("spheric2: gnuplot failed\n");
}

int spheric2_section(const spheric2_opts *o)
{
    summary_f = o->summary;
    series ex = {0};
    if (series_read(o->data_path, &ex))
        return 1;
    double t1 = o->t_end < 6.0 ? o->t_end : 6.0;
    char mpath[1024];
    snprintf(mpath, sizeof mpath, "%s/spheric2-metrics.csv", o->out_dir);
    FILE *mcsv = fopen(mpath, "w");
    if (!mcsv) {
        perror(mpath);
        series_free(&ex);
        return 1;
    }
    fprintf(mcsv,
            "# blobcast-bench-validate --only spheric2: each signal against the experiment "
            "over [0, %.2f] s on a 1 ms grid, unfiltered; arrival at 0.02 m or 1000 Pa\n"
            "particles,signal,rms,nrmse,peak_sim,t_peak_sim,peak_exp,t_peak_exp,"
            "arrival_sim,arrival_exp\n",
            t1);
    static char csvs[8][1024];
    const char *csvp[8];
    int ok = 1, n = o->ncounts > 8 ? 8 : o->ncounts;
    for (int r = 0; r < n && ok; r++) {
        snprintf(csvs[r], sizeof csvs[r], "%s/spheric2-%u.csv", o->out_dir, o->counts[r]);
        csvp[r] = csvs[r];
        series sim = {0};
        FILE *f = o->reuse ? fopen(csvs[r], "r") : NULL;
        if (f) {
            fclose(f);
            say("spheric2 %u: read %s (not run again)\n", o->counts[r], csvs[r]);
            ok = series_read(csvs[r], &sim) == 0;
        } else {
            ok = run_one(o, o->counts[r], csvs[r], &sim) == 0;
        }
        if (!ok) {
            series_free(&sim);
            break;
        }
        double tmax = sim.t[sim.count - 1] < t1 ? sim.t[sim.count - 1] : t1;
        say("spheric2 %u over [0, %.2f] s:  signal  NRMSE  RMS  peak sim@t / exp@t  arrival "
            "sim / exp\n",
            o->counts[r], tmax);
        for (int k = 0; k < NSIG; k++) {
            double thr = k < 8 ? 1000.0 : (k == 11 ? 0.0 : 0.02);
            metrics m = compare(&sim, &ex, k, 0.0, tmax, thr, 0.0);
            const char *unit = k < 8 ? "Pa" : "m";
            say("  %s  %5.1f %%  %8.4g %s  %8.4g@%.3f / %8.4g@%.3f  %6.3f / %6.3f\n", sig_name[k],
                100 * m.nrmse, m.rms, unit, m.peak_sim, m.t_peak_sim, m.peak_exp, m.t_peak_exp,
                m.arr_sim, m.arr_exp);
            fprintf(mcsv, "%u,%s,%.6g,%.5f,%.6g,%.4f,%.6g,%.4f,%.4f,%.4f\n", o->counts[r],
                    sig_name[k], m.rms, m.nrmse, m.peak_sim, m.t_peak_sim, m.peak_exp, m.t_peak_exp,
                    m.arr_sim, m.arr_exp);
            if (k == 9 && tmax >= 6.0 - 1e-3)
                say("  goal H2 NRMSE <= 10 %% over 0-6 s: %s (%.1f %%)\n",
                    m.nrmse <= 0.10 ? "met" : "not met", 100 * m.nrmse);
            else if (k == 9)
                say("  goal H2 NRMSE <= 10 %% over 0-6 s: not judged (the record ends at "
                    "%.2f s)\n",
                    tmax);
        }
        if (tmax >= 1.0) {
            /* As sampled, then as the experiment's 1 kHz record would hold it: each sample the
             * mean over its 1 ms interval. */
            for (int pass = 0; pass < 2; pass++) {
                metrics p1 = compare(&sim, &ex, 0, 0.0, 1.0, 1000.0, pass ? SAMPLE_INTERVAL : 0.0);
                double dv = p1.peak_sim / p1.peak_exp - 1.0;
                double dt = (p1.t_peak_sim - p1.t_peak_exp) / p1.t_peak_exp;
                say("  goal P1 first peak (t < 1 s) within 20 %% of %.0f Pa and 5 %% of %.3f s, "
                    "%s: %s (%.0f Pa, %+.1f %%; at %.3f s, %+.1f %%)\n",
                    p1.peak_exp, p1.t_peak_exp, pass ? "1 ms means" : "as sampled",
                    fabs(dv) <= 0.2 && fabs(dt) <= 0.05 ? "met" : "not met", p1.peak_sim, 100 * dv,
                    p1.t_peak_sim, 100 * dt);
                fprintf(mcsv, "%u,P1first%s,%.6g,%.5f,%.6g,%.4f,%.6g,%.4f,%.4f,%.4f\n",
                        o->counts[r], pass ? "_1ms" : "", p1.rms, p1.nrmse, p1.peak_sim,
                        p1.t_peak_sim, p1.peak_exp, p1.t_peak_exp, p1.arr_sim, p1.arr_exp);
            }
        }
        series_free(&sim);
    }
    fclose(mcsv);
    if (ok)
        chart(o, csvp, n);
    series_free(&ex);
    return ok ? 0 : 1;
}
