/* bench_validate_fastest.c: where the rest tank's fastest particles are, for --only rest.
 *
 * The still tank's "max speed" is one particle's; this file says which. Each 0.1 s sample
 * writes, to validate-rest-speeds.csv, the speed's percentiles over the fluid (50, 90, 99,
 * 99.9 % and the max) and the count above 5 mm/s, and to validate-rest-fastest.csv the
 * REST_FASTEST fastest particles, each with where it is (height above the floor, depth
 * below the highest fluid particle, distance to the nearest side wall, all in spacings
 * s), its neighbours within the support h (fluid, wall), its kernel sum
 * sum_j V_j W_ij over both (V_j = m_j / rho_j; about 1 inside the fluid, about 0.5 at a
 * flat free surface: the surface's kernel truncation), its density error, its
 * acceleration in g and its velocity's direction (the vertical component over the speed). */
#include "bench_validate.h"
#include "xalloc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { REST_FASTEST = 5 };

static float sp_at(const float *v)
{
    return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

void rest_fastest_header(FILE *speeds, FILE *fastest)
{
    fprintf(speeds, "model,t,p50,p90,p99,p999,max,above_5mm\n");
    fprintf(fastest, "model,t,rank,index,speed,floor_s,depth_s,side_s,fluid_nb,wall_nb,"
                     "kernel_sum,rho_err,accel_g,vy_over_speed\n");
}

void rest_fastest_sample(FILE *speeds, FILE *fastest, const sph_world *w, rest_speed_pct *out)
{
    const uint32_t n = w->n;
    if (out)
        *out = (rest_speed_pct){0};
    if (!n)
        return;
    float *sp = xmalloc_array(n, sizeof *sp);
    uint32_t top[REST_FASTEST];
    int ntop = 0;
    float ytop = -INFINITY;
    for (uint32_t i = 0; i < n; i++) {
        const float *v = w->v + 3 * (size_t)i;
        sp[i] = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        ytop = fmaxf(ytop, w->x[3 * (size_t)i + 1]);
        /* insertion into the top list, fastest first, the lower index on ties */
        int k = ntop < REST_FASTEST ? ntop++ : REST_FASTEST;
        while (k > 0 && sp[top[k - 1]] < sp[i]) {
            if (k < REST_FASTEST)
                top[k] = top[k - 1];
            k--;
        }
        if (k < REST_FASTEST)
            top[k] = i;
    }
    float vmax = ntop ? sp[top[0]] : 0.0f;
    uint32_t above = 0;
    for (uint32_t i = 0; i < n; i++)
        above += sp[i] > 0.005f;
    qsort(sp, n, sizeof *sp, cmp_float);
    rest_speed_pct pc = {
        .p50 = sp[(size_t)(0.50 * (n - 1))],
        .p90 = sp[(size_t)(0.90 * (n - 1))],
        .p99 = sp[(size_t)(0.99 * (n - 1))],
        .p999 = sp[(size_t)(0.999 * (n - 1))],
        .max = vmax,
        .above = above,
    };
    free(sp);
    if (out)
        *out = pc;
    const char *mname = sph_model_name(w->params.model);
    fprintf(speeds, "%s,%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%u\n", mname, w->time, (double)pc.p50,
            (double)pc.p90, (double)pc.p99, (double)pc.p999, (double)pc.max, pc.above);
    const float s = w->params.spacing, h = w->params.h, rho0 = w->params.rest_density;
    const float g = sqrtf(w->params.gravity[0] * w->params.gravity[0] +
                          w->params.gravity[1] * w->params.gravity[1] +
                          w->params.gravity[2] * w->params.gravity[2]);
    for (int r = 0; r < ntop; r++) {
        uint32_t i = top[r];
        const float *xi = w->x + 3 * (size_t)i, *vi = w->v + 3 * (size_t)i;
        int nf = 0, nw = 0;
        double ksum = 0.0;
        for (uint32_t j = 0; j < n + w->nb; j++) {
            const float *xj = w->x + 3 * (size_t)j;
            float dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
            float d = sqrtf(dx * dx + dy * dy + dz * dz);
            if (d >= h)
                continue;
            float m = j < n ? w->params.mass : w->mass_b;
            if (w->rho[j] > 0.0f)
                ksum += (double)m / w->rho[j] * sph_w_wendland(&w->kern, d);
            if (j != i)
                j < n ? nf++ : nw++;
        }
        float side = INFINITY;
        for (int a = 0; a < 3; a += 2)
            side = fminf(side, fminf(xi[a] - w->tank.min[a], w->tank.max[a] - xi[a]));
        const float *ai = w->a + 3 * (size_t)i;
        float am = sqrtf(ai[0] * ai[0] + ai[1] * ai[1] + ai[2] * ai[2]);
        fprintf(fastest, "%s,%.3f,%d,%u,%.6f,%.2f,%.2f,%.2f,%d,%d,%.4f,%.5f,%.4f,%.3f\n", mname,
                w->time, r, i, (double)sp_at(vi), (double)((xi[1] - w->tank.min[1]) / s),
                (double)((ytop - xi[1]) / s), (double)(side / s), nf, nw, ksum,
                (double)(w->rho[i] / rho0 - 1.0f), (double)(g > 0.0f ? am / g : 0.0f),
                (double)(sp_at(vi) > 0.0f ? vi[1] / sp_at(vi) : 0.0f));
    }
    fflush(speeds);
    fflush(fastest);
}

void rest_dump_state(FILE *f, const sph_world *w)
{
    fprintf(f, "t,index,x,y,z,vx,vy,vz,rho,p,ax,ay,az\n");
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * (size_t)i, *v = w->v + 3 * (size_t)i, *a = w->a + 3 * (size_t)i;
        fprintf(f, "%.3f,%u,%.7g,%.7g,%.7g,%.6g,%.6g,%.6g,%.7g,%.6g,%.5g,%.5g,%.5g\n", w->time, i,
                (double)x[0], (double)x[1], (double)x[2], (double)v[0], (double)v[1], (double)v[2],
                (double)w->rho[i], (double)w->p[i], (double)a[0], (double)a[1], (double)a[2]);
    }
    fprintf(f, "\n\n");
    fflush(f);
}
