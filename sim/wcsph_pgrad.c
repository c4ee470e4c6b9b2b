/* wcsph_pgrad.c: opt-in pressure gradients for WCSPH (params.pgrad; 0, the default, is
 * wcsph.c's symmetric form and never reaches this file).
 *
 * Why. wcsph.c's pressure term, -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij, is
 * (for equal densities) -(1/rho) sum_j V_j (p_j - p_i) grad W_ij - (2 p_i / rho) E_i with
 * E_i = sum_j V_j grad W_ij: a consistent gradient plus a zeroth-order error that vanishes
 * only on a perfect lattice, and whose force grows with the pressure p_i. In a still tank
 * the pressure grows with depth, so a disordered arrangement feels a force ~ 2 g d |E_i|
 * (docs/simulator-issue22-still6.md measures it). Two standard remedies act on exactly
 * that term:
 *   SPH_PGRAD_DIFF  the difference form a_i = -sum_j m_j (p_j - p_i) / (rho_i rho_j) grad W_ij:
 *                   zeroth-order consistent (a uniform pressure exerts no force whatever the
 *                   arrangement), but the pair's forces on i and j are equal, not opposite,
 *                   so linear momentum is not conserved (e.g. Colagrossi & Landrini 2003
 *                   discuss the family; the difference form with shifting is what the
 *                   delta+-SPH of Sun et al. 2017 uses inside the fluid).
 *   SPH_PGRAD_KGC   Bonet & Lok's (1999) kernel gradient correction: grad W_ij is replaced by
 *                   L_i grad W_ij with L_i = (sum_j V_j (x_j - x_i) (x) grad W_ij)^-1 (over
 *                   fluid and walls), so that a linear field's gradient is exact. With the
 *                   symmetric form the pair uses (L_i + L_j) / 2 (antisymmetric, so momentum
 *                   is conserved; a wall pair L_i); with DIFF each side uses its own L. Where
 *                   det(sum) < SPH_KGC_DET_MIN (a particle with few neighbours) L is the
 *                   identity.
 * Both act only on the pressure term; the artificial and laminar viscosities are
 * wcsph.c's, with the plain kernel gradient. DIFF ignores SPH_WALL_PAIR_CLAMP (a pull is
 * not the sign of a pair's term there); p_b >= 0 and the other wall rules are unchanged.
 *
 * Cost. Unlike wcsph.c's forces, each pair is evaluated from both sides (i's whole list),
 * about twice the work, plus one pass over the lists for L with KGC: these are study
 * options. Each sum runs in list order and a thread writes only its own particles, so runs
 * stay bit-identical for any thread count. */
#include "sph_internal.h"

#include <math.h>
#include <string.h>

#define SPH_KGC_DET_MIN 0.05f

/* d = x_i - x_j (a coincident pair's fixed separation as in wcsph.c), r^2; 0 past h. */
static inline int pg_pair(const sph_world *w, uint32_t i, uint32_t j, float d[3], float *r2)
{
    const float *xi = w->x + 3 * (size_t)i, *xj = w->x + 3 * (size_t)j;
    d[0] = xi[0] - xj[0], d[1] = xi[1] - xj[1], d[2] = xi[2] - xj[2];
    float q2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (q2 >= w->kern.h2)
        return 0;
    if (q2 < 1e-10f * w->kern.h2) {
        float sep = (i < j ? 1e-3f : -1e-3f) * w->params.spacing;
        d[0] = 0.6f * sep, d[1] = 0.8f * sep, d[2] = 0.0f;
        q2 = sep * sep;
    }
    *r2 = q2;
    return 1;
}

/* y = L x for the symmetric L stored as xx, yy, zz, xy, xz, yz. */
static inline void sym_mul(const float *L, const float x[3], float y[3])
{
    y[0] = L[0] * x[0] + L[3] * x[1] + L[4] * x[2];
    y[1] = L[3] * x[0] + L[1] * x[1] + L[5] * x[2];
    y[2] = L[4] * x[0] + L[5] * x[1] + L[2] * x[2];
}

/* Bonet & Lok's L_i for each of thread t's fluid particles (into w->kgc). */
void sph_wcsph_kgc(void *vctx, int t, int nthreads)
{
    sph_step_ctx *ctx = vctx;
    sph_world *w = ctx->w;
    const uint32_t n = w->n, *start = w->nlist.start, *idx = w->nlist.idx;
    unsigned lo, hi;
    sph_pool_range(n, t, nthreads, &lo, &hi);
    for (unsigned i = lo; i < hi; i++) {
        double m[6] = {0, 0, 0, 0, 0, 0};
        for (uint32_t q = start[i]; q < start[i + 1]; q++) {
            uint32_t j = idx[q];
            float d[3], r2;
            if (j == i || !pg_pair(w, i, j, d, &r2))
                continue;
            /* V_j (x_j - x_i) (x) g d = -V_j g d d^T */
            float c = -(j >= n ? w->mass_b : w->params.mass) * w->inv_rho[j] *
                      sph_wendland_grad_factor(&w->kern, sqrtf(r2));
            m[0] += c * d[0] * d[0], m[1] += c * d[1] * d[1], m[2] += c * d[2] * d[2];
            m[3] += c * d[0] * d[1], m[4] += c * d[0] * d[2], m[5] += c * d[1] * d[2];
        }
        /* the inverse by cofactors (the matrix is symmetric) */
        double c0 = m[1] * m[2] - m[5] * m[5], c1 = m[0] * m[2] - m[4] * m[4],
               c2 = m[0] * m[1] - m[3] * m[3], c3 = m[4] * m[5] - m[3] * m[2],
               c4 = m[3] * m[5] - m[4] * m[1], c5 = m[3] * m[4] - m[0] * m[5];
        double det = m[0] * c0 + m[3] * c3 + m[4] * c4;
        float *L = w->kgc + 6 * (size_t)i;
        if (det > SPH_KGC_DET_MIN && isfinite(det)) {
            double id = 1.0 / det;
            L[0] = (float)(c0 * id), L[1] = (float)(c1 * id), L[2] = (float)(c2 * id);
            L[3] = (float)(c3 * id), L[4] = (float)(c4 * id), L[5] = (float)(c5 * id);
        } else {
            L[0] = L[1] = L[2] = 1.0f, L[3] = L[4] = L[5] = 0.0f;
        }
    }
}

/* Accelerations with params.pgrad's pressure term (the file's essay); the viscous terms and
 * gravity as in sph_wcsph_forces. */
void sph_wcsph_forces_pgrad(void *vctx, int t, int nthreads)
{
    sph_step_ctx *ctx = vctx;
    sph_world *w = ctx->w;
    sph_thread_out *o = &ctx->out[t];
    const sph_params *pp = &w->params;
    const uint32_t n = w->n, *start = w->nlist.start, *idx = w->nlist.idx;
    const int diff = (pp->pgrad & SPH_PGRAD_DIFF) != 0, kgc = (pp->pgrad & SPH_PGRAD_KGC) != 0;
    const int pair_clamp = (pp->wall_rules & SPH_WALL_PAIR_CLAMP) != 0,
              wall_av = !(pp->wall_rules & SPH_WALL_NO_AV);
    const float hs = 0.5f * pp->h, eta2 = 0.01f * hs * hs, av = pp->alpha * pp->sound_speed * hs,
                mu2 = 2.0f * pp->viscosity;
    unsigned lo, hi;
    sph_pool_range(n, t, nthreads, &lo, &hi);
    float amax2 = 0.0f;
    for (unsigned i = lo; i < hi; i++) {
        const float *vi = w->v + 3 * (size_t)i, *Li = kgc ? w->kgc + 6 * (size_t)i : NULL;
        const float rhoi = w->rho[i];
        double acc[3] = {0.0, 0.0, 0.0};
        for (uint32_t q = start[i]; q < start[i + 1]; q++) {
            uint32_t j = idx[q];
            float d[3], r2;
            if (j == i || !pg_pair(w, i, j, d, &r2))
                continue;
            const int wall = j >= n;
            const float g = sph_wendland_grad_factor(&w->kern, sqrtf(r2)),
                        mj = wall ? w->mass_b : pp->mass;
            float pij;
            if (diff) {
                pij = (w->p[j] - w->p[i]) * w->inv_rho[i] * w->inv_rho[j];
            } else {
                pij = w->p_rho2[i] + w->p_rho2[j];
                if (wall && pij < 0.0f && pair_clamp)
                    pij = 0.0f; /* a wall pushes, never pulls */
            }
            float gd[3] = {d[0], d[1], d[2]};
            if (kgc) {
                float li[3];
                sym_mul(Li, d, li);
                if (!diff && !wall) { /* (L_i + L_j) / 2, the pair's forces opposite */
                    float lj[3];
                    sym_mul(w->kgc + 6 * (size_t)j, d, lj);
                    for (int a = 0; a < 3; a++)
                        gd[a] = 0.5f * (li[a] + lj[a]);
                } else {
                    memcpy(gd, li, sizeof gd);
                }
            }
            float vij[3];
            for (int a = 0; a < 3; a++)
                vij[a] = wall ? vi[a] : vi[a] - w->v[3 * (size_t)j + a];
            float vr = vij[0] * d[0] + vij[1] * d[1] + vij[2] * d[2];
            float cp = -mj * pij * g, cv = 0.0f;
            if (vr < 0.0f && (!wall || wall_av))
                cv = mj * g * 2.0f * av * vr / ((r2 + eta2) * (rhoi + w->rho[j]));
            for (int a = 0; a < 3; a++)
                acc[a] += cp * gd[a] + cv * d[a];
            if (mu2 > 0.0f) {
                float lf = mj * mu2 * g * r2 / (rhoi * w->rho[j] * (r2 + eta2));
                for (int a = 0; a < 3; a++)
                    acc[a] += lf * (vi[a] - w->v[3 * (size_t)j + a]);
            }
        }
        float *ai = w->a + 3 * (size_t)i;
        for (int a = 0; a < 3; a++)
            ai[a] = (float)acc[a] + ctx->g[a];
        float a2 = ai[0] * ai[0] + ai[1] * ai[1] + ai[2] * ai[2];
        if (a2 > amax2)
            amax2 = a2;
    }
    o->amax2 = amax2;
}
