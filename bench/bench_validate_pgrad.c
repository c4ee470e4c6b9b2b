/* bench_validate_pgrad.c: the pressure force's zeroth-order error in the rest tank, for
 * --only rest (issue 22's still tank, sixth round).
 *
 * For a fluid particle i, with V_j = m_j / rho_j over its fluid and wall neighbours and
 * grad W_ij = g(r) (x_i - x_j), the run's symmetric pressure term splits into
 *   a_sym  = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij          (what the run uses)
 *   a_cons = -sum_j m_j (p_j - p_i) / (rho_i rho_j) grad W_ij               (the difference form)
 *   a_err  = a_sym - a_cons ~ -(2 p_i / rho_i) E_i,  E_i = sum_j V_j grad W_ij,
 * the zeroth-order error, zero on a perfect lattice, growing with the pressure. The
 * artificial viscosity's term a_av is summed the same way. Written:
 *   validate-rest-gradsum.csv  every 0.1 s sample: over the fluid at least h below the highest
 *       particle, the 50th and 99th percentiles of |E_i| h and of |a_err| / g; the median of
 *       both over the fastest 1 %; and the power per unit mass of each term summed over the
 *       whole fluid, sum_i v_i . a (W/kg over n): what feeds or drains the motion;
 *   validate-rest-track.csv    with --rest-track I: the same split for particle I after every
 *       step, with the parts of each term along v (in g), so the work each does along I's
 *       path is their time integral times g |v|.
 * The pair clamp against walls (SPH_WALL_PAIR_CLAMP) is applied to a_sym as the run does;
 * a_cons has none. These are sums over the run's lists, which hold every pair within h. */
#include "bench_validate.h"
#include "xalloc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct rest_split {
    double e[3], sym[3], cons[3], err[3], av[3];
} rest_split;

static void split_particle(const sph_world *w, uint32_t i, rest_split *s)
{
    memset(s, 0, sizeof *s);
    const sph_params *pp = &w->params;
    const uint32_t n = w->n;
    const float *xi = w->x + 3 * (size_t)i, *vi = w->v + 3 * (size_t)i;
    const float hs = 0.5f * pp->h, eta2 = 0.01f * hs * hs, av = pp->alpha * pp->sound_speed * hs;
    const int clamp = (pp->wall_rules & SPH_WALL_PAIR_CLAMP) != 0,
              wall_av = !(pp->wall_rules & SPH_WALL_NO_AV);
    for (uint32_t q = w->nlist.start[i]; q < w->nlist.start[i + 1]; q++) {
        uint32_t j = w->nlist.idx[q];
        const float *xj = w->x + 3 * (size_t)j;
        float d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
        float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (j == i || r2 >= w->kern.h2 || r2 <= 0.0f)
            continue;
        const int wall = j >= n;
        const double g = sph_wendland_grad_factor(&w->kern, sqrtf(r2)),
                     mj = wall ? w->mass_b : pp->mass;
        double psym = (double)w->p_rho2[i] + w->p_rho2[j];
        if (wall && psym < 0.0 && clamp)
            psym = 0.0;
        double pcons = ((double)w->p[j] - w->p[i]) * w->inv_rho[i] * w->inv_rho[j];
        float vr = 0.0f;
        for (int a = 0; a < 3; a++)
            vr += (wall ? vi[a] : vi[a] - w->v[3 * (size_t)j + a]) * d[a];
        double cav = 0.0;
        if (vr < 0.0f && (!wall || wall_av))
            cav = mj * g * 2.0 * av * vr / ((r2 + eta2) * ((double)w->rho[i] + w->rho[j]));
        for (int a = 0; a < 3; a++) {
            s->e[a] += mj * w->inv_rho[j] * g * d[a];
            s->sym[a] += -mj * psym * g * d[a];
            s->cons[a] += -mj * pcons * g * d[a];
            s->av[a] += cav * d[a];
        }
    }
    for (int a = 0; a < 3; a++)
        s->err[a] = s->sym[a] - s->cons[a];
}

static double norm3(const double *v)
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static double gravity_norm(const sph_world *w)
{
    const float *g = w->params.gravity;
    return sqrt((double)g[0] * g[0] + (double)g[1] * g[1] + (double)g[2] * g[2]);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double pct(double *v, size_t n, double f)
{
    if (!n)
        return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    return v[(size_t)(f * (double)(n - 1))];
}

void rest_gradsum_header(FILE *f)
{
    fprintf(f, "t,bulk,eh_p50,eh_p99,err_g_p50,err_g_p99,fast,eh_fast_p50,err_g_fast_p50,"
               "power_cons,power_err,power_av,power_gravity\n");
}

void rest_gradsum_sample(FILE *f, const sph_world *w)
{
    const uint32_t n = w->n;
    if (!n || !w->step) { /* no lists before the first step: an empty row */
        fprintf(f, "%.3f,0,,,,,0,,,,,,\n", w->time);
        return;
    }
    const double h = w->params.h, g = gravity_norm(w);
    float ytop = -INFINITY;
    for (uint32_t i = 0; i < n; i++)
        ytop = fmaxf(ytop, w->x[3 * (size_t)i + 1]);
    double *eh = xmalloc_array(n, sizeof *eh), *eg = xmalloc_array(n, sizeof *eg),
           *sp = xmalloc_array(n, sizeof *sp), *spk = xmalloc_array(n, sizeof *spk);
    double *ehall = xmalloc_array(n, sizeof *ehall), *egall = xmalloc_array(n, sizeof *egall),
           *ehf = xmalloc_array(n, sizeof *ehf), *egf = xmalloc_array(n, sizeof *egf);
    size_t nb = 0;
    double pw[4] = {0, 0, 0, 0};
    for (uint32_t i = 0; i < n; i++) {
        rest_split s;
        split_particle(w, i, &s);
        const float *v = w->v + 3 * (size_t)i, *gv = w->params.gravity;
        ehall[i] = norm3(s.e) * h, egall[i] = norm3(s.err) / g;
        sp[i] = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
        for (int a = 0; a < 3; a++) {
            pw[0] += v[a] * s.cons[a], pw[1] += v[a] * s.err[a], pw[2] += v[a] * s.av[a];
            pw[3] += v[a] * gv[a];
        }
        if (w->x[3 * (size_t)i + 1] <= ytop - h)
            eh[nb] = ehall[i], eg[nb] = egall[i], nb++;
    }
    /* the fastest 1 %: the speed's 99th percentile as the threshold */
    memcpy(spk, sp, n * sizeof *sp);
    double thr = pct(spk, n, 0.99);
    size_t nf = 0;
    for (uint32_t i = 0; i < n; i++)
        if (sp[i] >= thr)
            ehf[nf] = ehall[i], egf[nf] = egall[i], nf++;
    double eh50 = pct(eh, nb, 0.5), eh99 = pct(eh, nb, 0.99), eg50 = pct(eg, nb, 0.5),
           eg99 = pct(eg, nb, 0.99), fe = pct(ehf, nf, 0.5), fg = pct(egf, nf, 0.5);
    fprintf(f, "%.3f,%zu,%.5f,%.5f,%.5f,%.5f,%zu,%.5f,%.5f,%.4e,%.4e,%.4e,%.4e\n", w->time, nb,
            eh50, eh99, eg50, eg99, nf, fe, fg, pw[0] / n, pw[1] / n, pw[2] / n, pw[3] / n);
    fflush(f);
    free(eh), free(eg), free(sp), free(spk), free(ehall), free(egall), free(ehf), free(egf);
}

void rest_track_header(FILE *f)
{
    fprintf(f, "t,index,speed,p,depth_s,eh,sym_g,cons_g,err_g,av_g,cons_par_g,err_par_g,av_par_g,"
               "grav_par_g\n");
}

void rest_track_sample(FILE *f, const sph_world *w, uint32_t i)
{
    if (i >= w->n || !w->step)
        return;
    rest_split s;
    split_particle(w, i, &s);
    const double g = gravity_norm(w);
    const float *v = w->v + 3 * (size_t)i, *gv = w->params.gravity;
    double sp = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    double par[4] = {0, 0, 0, 0};
    for (int a = 0; a < 3; a++) {
        double u = sp > 0.0 ? v[a] / sp : 0.0;
        par[0] += u * s.cons[a], par[1] += u * s.err[a], par[2] += u * s.av[a];
        par[3] += u * gv[a];
    }
    float ytop = -INFINITY;
    for (uint32_t k = 0; k < w->n; k++)
        ytop = fmaxf(ytop, w->x[3 * (size_t)k + 1]);
    fprintf(f, "%.6f,%u,%.6f,%.2f,%.2f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", w->time, i,
            sp, (double)w->p[i], (double)((ytop - w->x[3 * (size_t)i + 1]) / w->params.spacing),
            norm3(s.e) * w->params.h, norm3(s.sym) / g, norm3(s.cons) / g, norm3(s.err) / g,
            norm3(s.av) / g, par[0] / g, par[1] / g, par[2] / g, par[3] / g);
}
