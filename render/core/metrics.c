/* metrics.c: candidate vs reference statistics (metrics.h).
 *
 * One pass over the pixels; sums in double. A candidate hit with a non-finite depth or
 * normal is a defect of the candidate, so it is counted (nan_pixels) rather than folded into
 * an average where a NaN would poison it or an "ignore NaN" would hide it. Coverage still
 * counts such a pixel by its mask.
 */
#include "metrics.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct acc2 {
    uint64_t n;
    double sum, sum2, max;
} acc2;

static void acc_add(acc2 *a, double v)
{
    a->n++;
    a->sum += v;
    a->sum2 += v * v;
    if (v > a->max)
        a->max = v;
}

static double angle_deg(const double *ref, const float *cand)
{
    double c[3] = {cand[0], cand[1], cand[2]};
    double lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    double lr = sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
    /* atan2 of |cross| and dot is accurate at small angles, where acos is not */
    double x[3] = {c[1] * ref[2] - c[2] * ref[1], c[2] * ref[0] - c[0] * ref[2],
                   c[0] * ref[1] - c[1] * ref[0]};
    double cr = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / (lc * lr);
    double dot = (c[0] * ref[0] + c[1] * ref[1] + c[2] * ref[2]) / (lc * lr);
    return atan2(cr, dot) * 180.0 / M_PI;
}

int core_metrics_compare(const core_cpuref_image *ref, const uint8_t *mask, const float *depth,
                         const float *normal, double R, core_metrics *m)
{
    memset(m, 0, sizeof *m);
    if (!ref || !depth || !ref->mask || !(R > 0.0) || ref->width <= 0 || ref->height <= 0)
        return -EINVAL;
    size_t n = (size_t)ref->width * ref->height;
    m->pixels = n;
    acc2 dep = {0}, depu = {0}, nor = {0}, noru = {0};
    for (size_t p = 0; p < n; p++) {
        int rh = ref->mask[p] != 0;
        int amb = ref->ambiguous && ref->ambiguous[p];
        int ch = mask ? mask[p] != 0 : (depth[p] > 0.0f || isnan(depth[p]));
        m->ref_hits += rh;
        m->cand_hits += ch;
        m->ambiguous += amb;
        const float *cn = normal ? normal + 3 * p : NULL;
        int bad = 0;
        if (ch) {
            bad = !isfinite(depth[p]);
            if (cn) {
                bad |= !isfinite(cn[0]) || !isfinite(cn[1]) || !isfinite(cn[2]);
                bad |= !bad && cn[0] == 0.0f && cn[1] == 0.0f && cn[2] == 0.0f;
            }
            m->nan_pixels += bad; /* wherever the candidate hit, extra pixels included */
        }
        if (rh != ch) {
            m->mismatch++;
            m->mismatch_unamb += !amb;
            m->missed += rh;
            m->extra += ch;
            continue;
        }
        if (!rh || bad)
            continue;
        double e = fabs((double)depth[p] - ref->depth[p]) / R;
        acc_add(&dep, e);
        if (!amb)
            acc_add(&depu, e);
        if (cn) {
            double a = angle_deg(ref->normal + 3 * p, cn);
            acc_add(&nor, a);
            if (!amb)
                acc_add(&noru, a);
        }
    }
    m->both = dep.n;
    m->normals = nor.n;
    m->mismatch_pct = 100.0 * (double)m->mismatch / (double)n;
    uint64_t un = n - m->ambiguous;
    m->mismatch_unamb_pct = un ? 100.0 * (double)m->mismatch_unamb / (double)un : 0.0;
    m->depth_rms = dep.n ? sqrt(dep.sum2 / dep.n) : 0.0;
    m->depth_max = dep.max;
    m->depth_rms_unamb = depu.n ? sqrt(depu.sum2 / depu.n) : 0.0;
    m->depth_max_unamb = depu.max;
    m->normal_mean_deg = nor.n ? nor.sum / nor.n : 0.0;
    m->normal_max_deg = nor.max;
    m->normal_mean_unamb_deg = noru.n ? noru.sum / noru.n : 0.0;
    m->normal_max_unamb_deg = noru.max;
    return 0;
}

int core_metrics_format(const core_metrics *m, char *buf, size_t len)
{
    return snprintf(buf, len,
                    "mismatch %.4f%% (%llu px; unamb %.4f%%) depth rms %.3g max %.3g R normal "
                    "mean %.3g max %.3g deg nan %llu",
                    m->mismatch_pct, (unsigned long long)m->mismatch, m->mismatch_unamb_pct,
                    m->depth_rms, m->depth_max, m->normal_mean_deg, m->normal_max_deg,
                    (unsigned long long)m->nan_pixels);
}
