/* wcsph_pgrad.c: opt-in pressure gradients for WCSPH (params.pgrad; 0, the default, is
 * wcsph.c's symmetric form and never reaches this file).
 *
 * Why. wcsph.c's pressure term, -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W_ij, is
 * (for equal densities) -(1/rho) sum_j V_j (p_j - p_i) grad W_ij - (2 p_i / rho) E_i with
 * E_i = sum_j V_j grad W_ij: a consistent gradient plus a zeroth-order error that vanishes
 * only on a perfect lattice, and whose force grows with the pressure p_i. In a still tank
 * the pressure grows with depth, so a disordered arrangement feels ~ 2 g d |E_i|
 * (docs/simulator-issue22-still6.md measures it and the options below). Two standard
 * remedies act on exactly that term:
 *   SPH_PGRAD_DIFF  the difference form a_i = -sum_j m_j (p_j - p_i) / (rho_i rho_j) grad W_ij
 *                   (the "relative pressure" form, e.g. Abel 2011, MNRAS 413): a uniform
 *                   pressure exerts no force whatever the arrangement, but the pair's
 *                   forces on i and j are equal, not opposite, so linear momentum is not
 *                   conserved, and nothing resists two particles closing in (no pairwise
 *                   repulsion from the pressure itself).
 *   SPH_PGRAD_KGC   Bonet & Lok's (1999) kernel gradient correction: grad W_ij becomes
 *                   L_i grad W_ij with L_i = (sum_j V_j (x_j - x_i) (x) grad W_ij)^-1 (fluid
 *                   and walls), so that a linear field's gradient is exact. With the
 *                   symmetric form a pair uses (L_i + L_j) / 2 (antisymmetric: momentum is
 *                   conserved; a wall pair L_i); with DIFF each side its own L. Where
 *                   det < SPH_KGC_DET_MIN, L is the identity.
 * Both act in the bulk only: where div r = trace(sum_j V_j (x_j - x_i) (x) grad W_ij) >=
 * 2.75, the free-surface test the shifting uses (sph_step.c); with params.transport, the
 * transport velocity's inner set instead (wcsph_transport.c: the test passed by the particle
 * and by every fluid neighbour within h, where the push keeps the order that this file's
 * difference form cannot). Elsewhere a particle keeps the identity and the symmetric form. Applied
 * everywhere, both broke the still tank at the surface: the difference form's one-sided gradient
 * there holds up about half of the top layer's weight (it fell at about g and blew up in 53 steps),
 * and L's factor of about 2 across a flat surface doubles the symmetric form's surface term (the
 * column rose 1 %/s). Both act only on the pressure term; the artificial and laminar viscosities
 * are wcsph.c's, with the plain kernel gradient. DIFF ignores SPH_WALL_PAIR_CLAMP (a pull is not
 * the sign of a pair's term there); p_b >= 0 and the other wall rules are unchanged.
 *
 * Cost. Unlike wcsph.c's forces, each pair is evaluated from both sides (i's whole list),
 * about twice the work, plus one pass over the lists for L and the bulk flag: these are
 * study options. Each sum runs in list order and a thread writes only its own particles, so
 * runs stay bit-identical for any thread count. */
#include "sph_internal.h"

#include <math.h>
#include <string.h>

#define SPH_KGC_DET_MIN 0.05f
#define PG_STRIDE SPH_PGRAD_STRIDE

/* y = L x for the symmetric L stored as xx, yy, zz, xy, xz, yz. */
static inline void sym_mul(const float *L, const float x[3], float y[3])
{
    y[0] = L[0] * x[0] + L[3] * x[1] + L[4] * x[2];
    y[1] = L[3] * x[0] + L[1] * x[1] + L[5] * x[2];
    y[2] = L[4] * x[0] + L[5] * x[1] + L[2] * x[2];
}

/* For each of thread t's fluid particles, into w->kgc (PG_STRIDE floats each): Bonet & Lok's
 * L_i with SPH_PGRAD_KGC (else the identity), and whether i is in the bulk: div r = trace of
 * sum_j V_j (x_j - x_i) (x) grad W_ij >= SPH_BULK_DIVR, the free-surface test the shifting
 * uses (sph_step.c; 3 inside a full lattice, about 1.5 at a flat free surface). A particle
 * outside the bulk keeps the identity and the symmetric form. */
void sph_wcsph_kgc(void *vctx, int t, int nthreads)
{
    sph_step_ctx *ctx = vctx;
    sph_world *w = ctx->w;
    const uint32_t n = w->n, *start = w->nlist.start, *idx = w->nlist.idx;
    const int kgc = (w->params.pgrad & SPH_PGRAD_KGC) != 0,
              all = (w->params.pgrad & SPH_PGRAD_ALL) != 0,
              blend = (w->params.pgrad & SPH_PGRAD_BLEND) != 0 && w->tv_inner;
    unsigned lo, hi;
    sph_pool_range(n, t, nthreads, &lo, &hi);
    for (unsigned i = lo; i < hi; i++) {
        double m[6] = {0, 0, 0, 0, 0, 0};
        /* SPH_PGRAD_BLEND: sum_j W_ij inner_j / sum_j W_ij over the fluid, i itself included */
        double wsum = blend ? sph_w_wendland(&w->kern, 0.0f) : 0.0,
               winner = blend && (w->tv_inner[i] & 2) ? wsum : 0.0;
        for (uint32_t q = start[i]; q < start[i + 1]; q++) {
            uint32_t j = idx[q];
            float d[3], r2;
            if (j == i || !sph_pair_sep(w, i, j, d, &r2))
                continue;
            /* V_j (x_j - x_i) (x) g d = -V_j g d d^T */
            float c = -(j >= n ? w->mass_b : w->params.mass) * w->inv_rho[j] *
                      sph_wendland_grad_factor(&w->kern, sqrtf(r2));
            m[0] += c * d[0] * d[0], m[1] += c * d[1] * d[1], m[2] += c * d[2] * d[2];
            m[3] += c * d[0] * d[1], m[4] += c * d[0] * d[2], m[5] += c * d[1] * d[2];
            if (blend && j < n) {
                double wij = sph_w_wendland(&w->kern, sqrtf(r2));
                wsum += wij;
                if (w->tv_inner[j] & 2)
                    winner += wij;
            }
        }
        float *L = w->kgc + PG_STRIDE * (size_t)i;
        /* with the transport velocity, its inner set (wcsph_transport.c, run before) */
        float bulk = w->tv_inner && w->params.transport > 0.0f
                         ? ((w->tv_inner[i] & 2) ? 1.0f : 0.0f)
                         : (m[0] + m[1] + m[2] >= SPH_BULK_DIVR ? 1.0f : 0.0f);
        if (all)
            bulk = 1.0f;
        else if (blend)
            bulk = (float)(winner / wsum);
        L[6] = bulk;
        L[0] = L[1] = L[2] = 1.0f, L[3] = L[4] = L[5] = 0.0f;
        if ((!kgc && !all) || !(bulk > 0.0f))
            continue;
        /* the inverse by cofactors (the matrix is symmetric) */
        double c0 = m[1] * m[2] - m[5] * m[5], c1 = m[0] * m[2] - m[4] * m[4],
               c2 = m[0] * m[1] - m[3] * m[3], c3 = m[4] * m[5] - m[3] * m[2],
               c4 = m[3] * m[5] - m[4] * m[1], c5 = m[3] * m[4] - m[0] * m[5];
        double det = m[0] * c0 + m[3] * c3 + m[4] * c4;
        const int ok = det > SPH_KGC_DET_MIN && isfinite(det);
        if (ok && kgc) {
            double id = 1.0 / det;
            L[0] = (float)(c0 * id), L[1] = (float)(c1 * id), L[2] = (float)(c2 * id);
            L[3] = (float)(c3 * id), L[4] = (float)(c4 * id), L[5] = (float)(c5 * id);
        } else if (!ok && (all || blend)) {
            L[6] = 0.0f; /* a badly conditioned matrix (a corner, a lone particle): symmetric */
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
              wall_av = !(pp->wall_rules & SPH_WALL_NO_AV),
              riemann = pp->dissipation == SPH_DISSIPATION_RIEMANN;
    const float hs = 0.5f * pp->h, eta2 = 0.01f * hs * hs, av = pp->alpha * pp->sound_speed * hs,
                mu2 = 2.0f * pp->viscosity;
    unsigned lo, hi;
    sph_pool_range(n, t, nthreads, &lo, &hi);
    float amax2 = 0.0f;
    for (unsigned i = lo; i < hi; i++) {
        const float *vi = w->v + 3 * (size_t)i, *Li = w->kgc + PG_STRIDE * (size_t)i;
        const float rhoi = w->rho[i];
        /* the difference form in the bulk only; SPH_PGRAD_BLEND: wd of it, 1 - wd of the
         * symmetric form (both pressure terms summed, then mixed) */
        const int blend = diff && (pp->pgrad & SPH_PGRAD_BLEND) != 0;
        const float wd = diff ? (blend ? Li[6] : (Li[6] > 0.5f ? 1.0f : 0.0f)) : 0.0f;
        const int diff_i = wd > 0.0f, sym_i = blend ? wd < 1.0f : !diff_i;
        double acc[3] = {0.0, 0.0, 0.0}, accd[3] = {0.0, 0.0, 0.0};
        for (uint32_t q = start[i]; q < start[i + 1]; q++) {
            uint32_t j = idx[q];
            float d[3], r2;
            if (j == i || !sph_pair_sep(w, i, j, d, &r2))
                continue;
            const int wall = j >= n;
            const float g = sph_wendland_grad_factor(&w->kern, sqrtf(r2)),
                        mj = wall ? w->mass_b : pp->mass;
            float pij = 0.0f, pdj = 0.0f;
            if (diff_i)
                pdj = (w->p[j] - w->p[i]) * w->inv_rho[i] * w->inv_rho[j];
            if (sym_i) {
                pij = w->p_rho2[i] + w->p_rho2[j];
                if (wall && pij < 0.0f && pair_clamp)
                    pij = 0.0f; /* a wall pushes, never pulls */
            }
            float gd[3] = {d[0], d[1], d[2]}, gdd[3] = {d[0], d[1], d[2]};
            if (kgc) {
                float li[3];
                sym_mul(Li, d, li);
                memcpy(gdd, li, sizeof gdd);
                if (!wall) { /* (L_i + L_j) / 2, the pair's forces opposite */
                    float lj[3];
                    sym_mul(w->kgc + PG_STRIDE * (size_t)j, d, lj);
                    for (int a = 0; a < 3; a++)
                        gd[a] = 0.5f * (li[a] + lj[a]);
                } else {
                    memcpy(gd, li, sizeof gd);
                }
            }
            /* without the blend one form, summed as before the blend existed (bit for bit) */
            const float *gp = gd;
            float cp;
            if (blend) {
                cp = -mj * pij * g * (1.0f - wd);
                float cd = -mj * pdj * g;
                for (int a = 0; a < 3; a++)
                    accd[a] += cd * gdd[a];
            } else if (diff_i) {
                cp = -mj * pdj * g, gp = gdd;
            } else {
                cp = -mj * pij * g;
            }
            float vij[3];
            for (int a = 0; a < 3; a++)
                vij[a] = wall ? vi[a] : vi[a] - w->v[3 * (size_t)j + a];
            float vr = vij[0] * d[0] + vij[1] * d[1] + vij[2] * d[2];
            float cv = 0.0f;
            if (vr < 0.0f && (!wall || wall_av) && riemann) { /* wcsph.c force_cf_riemann */
                float du = -vr / sqrtf(r2), beta = pp->riemann_eta * du, rhoj = w->rho[j];
                beta = beta > pp->sound_speed ? pp->sound_speed : beta;
                cv = -mj * g * 0.5f * (rhoi + rhoj) * beta * du / (rhoi * rhoj);
            } else if (vr < 0.0f && (!wall || wall_av)) {
                cv = mj * g * 2.0f * av * vr / ((r2 + eta2) * (rhoi + w->rho[j]));
            }
            for (int a = 0; a < 3; a++)
                acc[a] += cp * gp[a] + cv * d[a];
            if (mu2 > 0.0f) {
                float lf = mj * mu2 * g * r2 / (rhoi * w->rho[j] * (r2 + eta2));
                for (int a = 0; a < 3; a++)
                    acc[a] += lf * (vi[a] - w->v[3 * (size_t)j + a]);
            }
        }
        if (blend)
            for (int a = 0; a < 3; a++)
                acc[a] += wd * accd[a];
        float *ai = w->a + 3 * (size_t)i;
        for (int a = 0; a < 3; a++)
            ai[a] = (float)acc[a] + ctx->g[a];
        float a2 = ai[0] * ai[0] + ai[1] * ai[1] + ai[2] * ai[2];
        if (a2 > amax2)
            amax2 = a2;
    }
    o->amax2 = amax2;
}
