/* mcubes.c: marching cubes of the node field (mcubes.h).
 *
 * The case table is not typed in: it is derived once (pthread_once) from the rule that
 * defines it. For a cube configuration (bit c set when corner c is inside, field >= T) every
 * face contributes segments between its sign-change edges: one segment for two crossings;
 * for four (a saddle face, inside corners diagonal) two segments, each cutting off one inside
 * corner. Each sign-change edge lies on two faces, so it has exactly two segment ends: the
 * segments form closed loops, which are fan-triangulated. Two cubes sharing a face see the
 * same corner signs and make the same segments there, hence a watertight mesh.
 *
 * The field of a z-layer of grid points is splatted node by node (every grid point within a
 * node's support gets that node's K and K^2), which visits exactly the nonzero terms; the
 * layers are swept bottom to top with the nodes sorted by their first layer, and only two
 * layers of values and edge-vertex indices are alive at once: memory O(n^2) for an n^3 grid.
 * Vertex refinement and normals use the exact field from a cell list (field.h).
 *
 * Reference: W. Lorensen, H. Cline, "Marching cubes", SIGGRAPH 1987; the face rule is the
 * "separate the inside corners" resolution of the ambiguous face (cf. Nielson & Hamann 1991
 * for the asymptotic decider, not used here).
 */
#include "mcubes.h"

#include "field.h"
#include "field_spec.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* ---- the case table ---- */

#define MC_MAX_TRI 12
static int8_t mc_table[256][3 * MC_MAX_TRI + 1]; /* edge triples, -1 terminated */
static pthread_once_t mc_once = PTHREAD_ONCE_INIT;

/* Corner c has bits x = c & 1, y = c >> 1 & 1, z = c >> 2 & 1. Edges 0-3 run along x, 4-7
 * along y, 8-11 along z. */
static const int mc_edge_corner[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                          {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
static const int mc_face[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                  {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};

static int mc_edge_of(int a, int b)
{
    for (int e = 0; e < 12; e++)
        if ((mc_edge_corner[e][0] == a && mc_edge_corner[e][1] == b) ||
            (mc_edge_corner[e][0] == b && mc_edge_corner[e][1] == a))
            return e;
    return -1;
}

static void mc_link(int adj[12][2], int a, int b)
{
    adj[a][adj[a][0] < 0 ? 0 : 1] = (int8_t)b;
    adj[b][adj[b][0] < 0 ? 0 : 1] = (int8_t)a;
}

/* Whether edges a and b lie on a common face of the cube. */
static int mc_share_face(int a, int b)
{
    for (int f = 0; f < 6; f++) {
        int ina = 0, inb = 0;
        for (int k = 0; k < 4; k++) {
            ina += mc_face[f][k] == mc_edge_corner[a][0] || mc_face[f][k] == mc_edge_corner[a][1];
            inb += mc_face[f][k] == mc_edge_corner[b][0] || mc_face[f][k] == mc_edge_corner[b][1];
        }
        if (ina == 2 && inb == 2)
            return 1;
    }
    return 0;
}

/* Triangulates the loop polygon loop[i..j] (closed by the side loop[i]-loop[j]) without a
 * diagonal between two vertices on a common cube face: such a diagonal lies in the face and
 * the neighbouring cube could make the same one (or a segment there), which would give an
 * edge of four triangles. Every other triangle edge is a face segment (shared with exactly
 * one neighbour) or a diagonal inside the cube (shared by exactly two of its triangles).
 * Returns 1 on success. */
static int mc_triangulate(const int *loop, int i, int j, int *tri, int *ntri)
{
    if (j - i < 2)
        return 1;
    for (int k = i + 1; k < j; k++) {
        int ok_ik = k == i + 1 || !mc_share_face(loop[i], loop[k]);
        int ok_kj = k == j - 1 || !mc_share_face(loop[k], loop[j]);
        if (!ok_ik || !ok_kj)
            continue;
        int save = *ntri;
        tri[3 * *ntri] = loop[i];
        tri[3 * *ntri + 1] = loop[k];
        tri[3 * *ntri + 2] = loop[j];
        (*ntri)++;
        if (mc_triangulate(loop, i, k, tri, ntri) && mc_triangulate(loop, k, j, tri, ntri))
            return 1;
        *ntri = save;
    }
    return 0;
}

static int mc_fan_fallbacks; /* loops the rule above could not triangulate (expected 0) */

static void mc_build_table(void)
{
    for (int cfg = 0; cfg < 256; cfg++) {
        int adj[12][2];
        for (int e = 0; e < 12; e++)
            adj[e][0] = adj[e][1] = -1;
        for (int f = 0; f < 6; f++) {
            const int *c = mc_face[f];
            int in[4], e[4], cross[4], nc = 0;
            for (int k = 0; k < 4; k++)
                in[k] = (cfg >> c[k]) & 1;
            for (int k = 0; k < 4; k++) {
                e[k] = mc_edge_of(c[k], c[(k + 1) & 3]); /* edge between corner k and k+1 */
                if (in[k] != in[(k + 1) & 3])
                    cross[nc++] = e[k];
            }
            if (nc == 2) {
                mc_link(adj, cross[0], cross[1]);
            } else if (nc == 4) {
                if (in[0]) { /* corners 0 and 2 inside: cut each off */
                    mc_link(adj, e[3], e[0]);
                    mc_link(adj, e[1], e[2]);
                } else { /* corners 1 and 3 inside */
                    mc_link(adj, e[0], e[1]);
                    mc_link(adj, e[2], e[3]);
                }
            }
        }
        int visited[12] = {0}, nt = 0;
        for (int e0 = 0; e0 < 12; e0++) {
            if (adj[e0][0] < 0 || visited[e0])
                continue;
            int loop[12], n = 0, prev = -1, cur = e0;
            do {
                loop[n++] = cur;
                visited[cur] = 1;
                int next = adj[cur][0] != prev ? adj[cur][0] : adj[cur][1];
                prev = cur;
                cur = next;
            } while (cur != e0 && n < 12);
            int tri[3 * MC_MAX_TRI], ntri = 0;
            if (!mc_triangulate(loop, 0, n - 1, tri, &ntri)) {
                /* cannot happen for cube loops; a plain fan keeps the mesh usable */
                ntri = 0;
                for (int k = 1; k + 1 < n; k++, ntri++) {
                    tri[3 * ntri] = loop[0];
                    tri[3 * ntri + 1] = loop[k];
                    tri[3 * ntri + 2] = loop[k + 1];
                }
                mc_fan_fallbacks++;
            }
            for (int k = 0; k < ntri && nt < MC_MAX_TRI; k++, nt++)
                for (int q = 0; q < 3; q++)
                    mc_table[cfg][3 * nt + q] = (int8_t)tri[3 * k + q];
        }
        mc_table[cfg][3 * nt] = -1;
    }
}

/* ---- extraction ---- */

mesh_mcubes_opts mesh_mcubes_opts_default(void)
{
    return (mesh_mcubes_opts){.n = 64, .refine_steps = 0};
}

typedef struct mc_ctx {
    const core_nodeset *s;
    const core_grid *grid;
    mesh_tris *m;
    double lo[3], h, T;
    int nx, ny, nz; /* cells */
    int refine;
    int overflow;
} mc_ctx;

static void mesh_push_vertex(mesh_tris *m, const double p[3], const double n[3])
{
    if (m->nverts == m->vcap) {
        m->vcap = m->vcap ? (m->vcap > UINT32_MAX / 2 ? UINT32_MAX : m->vcap * 2) : 4096;
        m->pos = xrealloc_array(m->pos, m->vcap, 3 * sizeof *m->pos);
        m->nrm = xrealloc_array(m->nrm, m->vcap, 3 * sizeof *m->nrm);
    }
    for (int k = 0; k < 3; k++) {
        m->pos[3 * (size_t)m->nverts + k] = (float)p[k];
        m->nrm[3 * (size_t)m->nverts + k] = (float)n[k];
    }
    m->nverts++;
}

static void mesh_push_tri(mesh_tris *m, uint32_t a, uint32_t b, uint32_t c)
{
    if (m->ntris == m->tcap) {
        m->tcap = m->tcap ? (m->tcap > UINT32_MAX / 2 ? UINT32_MAX : m->tcap * 2) : 8192;
        m->tri = xrealloc_array(m->tri, m->tcap, 3 * sizeof *m->tri);
    }
    uint32_t *t = m->tri + 3 * (size_t)m->ntris;
    t[0] = a;
    t[1] = b;
    t[2] = c;
    m->ntris++;
}

/* A vertex on the edge pa-pb (values fa, fb of field - T, one >= 0, the other < 0). */
static uint32_t mc_vertex(mc_ctx *c, const double pa[3], const double pb[3], double fa, double fb)
{
    if (c->m->nverts >= UINT32_MAX - 1) {
        c->overflow = 1;
        return 0;
    }
    double a[3] = {pa[0], pa[1], pa[2]}, b[3] = {pb[0], pb[1], pb[2]};
    for (int it = 0; it < c->refine; it++) {
        double mid[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
        double fm = core_grid_eval(c->grid, c->s->field, mid, NULL) - c->T;
        if ((fm >= 0.0) == (fa >= 0.0)) {
            memcpy(a, mid, sizeof a);
            fa = fm;
        } else {
            memcpy(b, mid, sizeof b);
            fb = fm;
        }
    }
    double t = fa / (fa - fb);
    if (!(t >= 0.0))
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    double p[3], g[3], n[3];
    for (int k = 0; k < 3; k++)
        p[k] = a[k] + t * (b[k] - a[k]);
    core_grid_eval(c->grid, c->s->field, p, g);
    double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (gl > 0.0) {
        for (int k = 0; k < 3; k++)
            n[k] = -g[k] / gl;
    } else { /* no gradient: point from the inside end to the outside end */
        double s = fa >= 0.0 ? 1.0 : -1.0, l = 0.0;
        for (int k = 0; k < 3; k++) {
            n[k] = s * (pb[k] - pa[k]);
            l += n[k] * n[k];
        }
        l = sqrt(l);
        for (int k = 0; k < 3; k++)
            n[k] /= l;
    }
    mesh_push_vertex(c->m, p, n);
    return c->m->nverts - 1;
}

typedef struct mc_node_span {
    uint32_t node;
    int k0, k1;   /* first and last layer the support reaches */
    double reach; /* radius of the sphere holding the support (core_node_reach) */
} mc_node_span;

static int span_cmp(const void *a, const void *b)
{
    const mc_node_span *x = a, *y = b;
    return (x->k0 > y->k0) - (x->k0 < y->k0);
}

/* Splats the active nodes into layer k: val = field - T at every grid point of the layer. */
static uint64_t mc_layer(const mc_ctx *c, int k, const mc_node_span *act, uint32_t nact, double *B,
                         double *A, double *val)
{
    const int px = c->nx + 1, py = c->ny + 1;
    const size_t np = (size_t)px * py;
    memset(B, 0, np * sizeof *B);
    memset(A, 0, np * sizeof *A);
    const double z = c->lo[2] + k * c->h;
    uint64_t evals = 0;
    for (uint32_t q = 0; q < nact; q++) {
        const core_node *n = &c->s->nodes[act[q].node];
        const float *g = core_nodeset_matrix(c->s, act[q].node);
        double R2 = g ? act[q].reach * act[q].reach : (double)n->r * n->r, dz = z - n->z;
        double rz2 = R2 - dz * dz;
        if (!(rz2 > 0.0))
            continue;
        double rz = sqrt(rz2), ir2 = 1.0 / R2;
        int i0 = (int)ceil((n->x - rz - c->lo[0]) / c->h),
            i1 = (int)floor((n->x + rz - c->lo[0]) / c->h);
        i0 = i0 < 0 ? 0 : i0;
        i1 = i1 > c->nx ? c->nx : i1;
        for (int i = i0; i <= i1; i++) {
            double dx = c->lo[0] + i * c->h - n->x;
            double ry2 = rz2 - dx * dx;
            if (!(ry2 > 0.0))
                continue;
            double ry = sqrt(ry2);
            int j0 = (int)ceil((n->y - ry - c->lo[1]) / c->h),
                j1 = (int)floor((n->y + ry - c->lo[1]) / c->h);
            j0 = j0 < 0 ? 0 : j0;
            j1 = j1 > c->ny ? c->ny : j1;
            for (int j = j0; j <= j1; j++) {
                double dy = c->lo[1] + j * c->h - n->y;
                double qq = (dx * dx + dy * dy + dz * dz) * ir2;
                if (g) { /* the support ellipsoid inside the sphere just walked */
                    const double v[3] = {dx, dy, dz};
                    double gv[3];
                    qq = fs_aniso_u(g, v, gv);
                }
                if (!(qq < 1.0))
                    continue;
                double kk = fs_kernel(qq, n->s);
                size_t p = (size_t)j * px + i;
                B[p] += kk;
                A[p] += kk * kk;
                evals++;
            }
        }
    }
    for (size_t p = 0; p < np; p++) {
        val[p] = fs_value(c->s->field == CORE_FIELD_CLASSIC, A[p], B[p]) - c->T;
    }
    return evals;
}

static void grid_point(const mc_ctx *c, int i, int j, int k, double p[3])
{
    p[0] = c->lo[0] + i * c->h;
    p[1] = c->lo[1] + j * c->h;
    p[2] = c->lo[2] + k * c->h;
}

/* Vertices on the x and y edges of layer k. */
static void mc_layer_edges(mc_ctx *c, int k, const double *v, uint32_t *ex, uint32_t *ey)
{
    const int px = c->nx + 1;
    double pa[3], pb[3];
    for (int j = 0; j <= c->ny; j++)
        for (int i = 0; i < c->nx; i++) {
            double fa = v[(size_t)j * px + i], fb = v[(size_t)j * px + i + 1];
            uint32_t *slot = &ex[(size_t)j * c->nx + i];
            *slot = UINT32_MAX;
            if ((fa >= 0.0) != (fb >= 0.0)) {
                grid_point(c, i, j, k, pa);
                grid_point(c, i + 1, j, k, pb);
                *slot = mc_vertex(c, pa, pb, fa, fb);
            }
        }
    for (int j = 0; j < c->ny; j++)
        for (int i = 0; i <= c->nx; i++) {
            double fa = v[(size_t)j * px + i], fb = v[(size_t)(j + 1) * px + i];
            uint32_t *slot = &ey[(size_t)j * px + i];
            *slot = UINT32_MAX;
            if ((fa >= 0.0) != (fb >= 0.0)) {
                grid_point(c, i, j, k, pa);
                grid_point(c, i, j + 1, k, pb);
                *slot = mc_vertex(c, pa, pb, fa, fb);
            }
        }
}

static void mc_emit(mc_ctx *c, const uint32_t v[3])
{
    const mesh_tris *m = c->m;
    const float *p0 = m->pos + 3 * (size_t)v[0], *p1 = m->pos + 3 * (size_t)v[1],
                *p2 = m->pos + 3 * (size_t)v[2];
    double e1[3], e2[3], ng[3], s = 0.0;
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)p1[k] - p0[k];
        e2[k] = (double)p2[k] - p0[k];
    }
    ng[0] = e1[1] * e2[2] - e1[2] * e2[1];
    ng[1] = e1[2] * e2[0] - e1[0] * e2[2];
    ng[2] = e1[0] * e2[1] - e1[1] * e2[0];
    for (int k = 0; k < 3; k++)
        s += ng[k] * ((double)m->nrm[3 * (size_t)v[0] + k] + m->nrm[3 * (size_t)v[1] + k] +
                      m->nrm[3 * (size_t)v[2] + k]);
    if (s < 0.0)
        mesh_push_tri(c->m, v[0], v[2], v[1]);
    else
        mesh_push_tri(c->m, v[0], v[1], v[2]);
}

/* The grid: cell h = the longest extent of the bounds / n, one padding cell each side. */
static int mc_grid_setup(mc_ctx *c, const core_nodeset *s, int n)
{
    double ext = 0.0;
    for (int k = 0; k < 3; k++) {
        double e = (double)s->bounds_max[k] - s->bounds_min[k];
        ext = e > ext ? e : ext;
    }
    if (!(ext > 0.0) || !isfinite(ext))
        return -EINVAL;
    c->h = ext / n;
    int dims[3];
    for (int k = 0; k < 3; k++) {
        double e = (double)s->bounds_max[k] - s->bounds_min[k];
        dims[k] = (int)ceil(e / c->h - 1e-9) + 2;
        if (dims[k] < 2)
            dims[k] = 2;
        c->lo[k] = s->bounds_min[k] - c->h;
    }
    c->nx = dims[0];
    c->ny = dims[1];
    c->nz = dims[2];
    return 0;
}

/* The layers [k0, k1] each node's support reaches, sorted by k0; returns how many nodes
 * reach any layer. */
static uint32_t mc_spans(const mc_ctx *c, mc_node_span *spans)
{
    uint32_t nspan = 0;
    for (uint32_t i = 0; i < c->s->count; i++) {
        const core_node *n = &c->s->nodes[i];
        double reach = core_node_reach(n, core_nodeset_matrix(c->s, i));
        int k0 = (int)ceil((n->z - reach - c->lo[2]) / c->h),
            k1 = (int)floor((n->z + reach - c->lo[2]) / c->h);
        k0 = k0 < 0 ? 0 : k0;
        k1 = k1 > c->nz ? c->nz : k1;
        if (k0 <= k1 && reach > 0.0 && isfinite(reach))
            spans[nspan++] = (mc_node_span){i, k0, k1, reach};
    }
    qsort(spans, nspan, sizeof *spans, span_cmp);
    return nspan;
}

/* Two layers of field values and their x/y edge vertices (0: layer k-1, 1: layer k), the z
 * edge vertices between them, and the sums of the layer being built. */
typedef struct mc_layers {
    size_t px, np; /* points per row, per layer */
    double *B, *A, *v0, *v1;
    uint32_t *ex0, *ex1, *ey0, *ey1, *ez;
} mc_layers;

static void mc_layers_alloc(mc_layers *L, const mc_ctx *c)
{
    L->px = (size_t)c->nx + 1;
    size_t py = (size_t)c->ny + 1;
    L->np = L->px * py;
    L->B = xmalloc_array(L->np, sizeof *L->B);
    L->A = xmalloc_array(L->np, sizeof *L->A);
    L->v0 = xmalloc_array(L->np, sizeof *L->v0);
    L->v1 = xmalloc_array(L->np, sizeof *L->v1);
    L->ex0 = xmalloc_array((size_t)c->nx * py, sizeof *L->ex0);
    L->ex1 = xmalloc_array((size_t)c->nx * py, sizeof *L->ex1);
    L->ey0 = xmalloc_array(L->px * c->ny, sizeof *L->ey0);
    L->ey1 = xmalloc_array(L->px * c->ny, sizeof *L->ey1);
    L->ez = xmalloc_array(L->np, sizeof *L->ez);
}

static void mc_layers_free(mc_layers *L)
{
    free(L->B);
    free(L->A);
    free(L->v0);
    free(L->v1);
    free(L->ex0);
    free(L->ex1);
    free(L->ey0);
    free(L->ey1);
    free(L->ez);
}

/* Layer k becomes layer k-1 of the next step. */
static void mc_layers_advance(mc_layers *L)
{
    double *tv = L->v0;
    L->v0 = L->v1;
    L->v1 = tv;
    uint32_t *te = L->ex0;
    L->ex0 = L->ex1;
    L->ex1 = te;
    te = L->ey0;
    L->ey0 = L->ey1;
    L->ey1 = te;
}

/* The z edges between layer k-1 (v0) and k (v1), then the cubes of slab k-1. */
static void mc_slab(mc_ctx *c, int k, mc_layers *L)
{
    const size_t px = L->px;
    double pa[3], pb[3];
    for (size_t p = 0; p < L->np; p++) {
        L->ez[p] = UINT32_MAX;
        if ((L->v0[p] >= 0.0) != (L->v1[p] >= 0.0)) {
            int i = (int)(p % px), j = (int)(p / px);
            grid_point(c, i, j, k - 1, pa);
            grid_point(c, i, j, k, pb);
            L->ez[p] = mc_vertex(c, pa, pb, L->v0[p], L->v1[p]);
        }
    }
    const double *v0 = L->v0, *v1 = L->v1;
    for (int j = 0; j < c->ny; j++)
        for (int i = 0; i < c->nx; i++) {
            size_t p = (size_t)j * px + i;
            double cv[8] = {v0[p], v0[p + 1], v0[p + px], v0[p + px + 1],
                            v1[p], v1[p + 1], v1[p + px], v1[p + px + 1]};
            int cfg = 0;
            for (int q = 0; q < 8; q++)
                cfg |= (cv[q] >= 0.0) << q;
            if (cfg == 0 || cfg == 255)
                continue;
            size_t xi = (size_t)j * c->nx + i, yi = (size_t)j * px + i;
            uint32_t ev[12] = {L->ex0[xi], L->ex0[xi + c->nx], L->ex1[xi],    L->ex1[xi + c->nx],
                               L->ey0[yi], L->ey0[yi + 1],     L->ey1[yi],    L->ey1[yi + 1],
                               L->ez[p],   L->ez[p + 1],       L->ez[p + px], L->ez[p + px + 1]};
            const int8_t *t = mc_table[cfg];
            for (int q = 0; t[q] >= 0; q += 3) {
                uint32_t tv[3] = {ev[t[q]], ev[t[q + 1]], ev[t[q + 2]]};
                mc_emit(c, tv);
            }
        }
}

int mesh_mcubes_extract(const core_nodeset *s, const mesh_mcubes_opts *opts, mesh_tris *out,
                        mesh_mcubes_stats *stats)
{
    mesh_mcubes_opts op = opts ? *opts : mesh_mcubes_opts_default();
    if (op.n < 4 || op.n > 1024 || op.refine_steps < 0 || op.refine_steps > 40)
        return -EINVAL;
    pthread_once(&mc_once, mc_build_table);
    mesh_tris_clear(out);
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (s->count == 0)
        return 0;
    mc_ctx c = {.s = s, .m = out, .T = s->threshold, .refine = op.refine_steps};
    if (mc_grid_setup(&c, s, op.n) != 0)
        return -EINVAL;
    core_grid *grid = core_grid_create_scene(s, 0.0);
    c.grid = grid;
    mc_node_span *spans = xmalloc_array(s->count, sizeof *spans);
    uint32_t nspan = mc_spans(&c, spans);
    mc_node_span *act = xmalloc_array(nspan ? nspan : 1, sizeof *act);
    uint32_t nact = 0, next = 0;
    mc_layers L;
    mc_layers_alloc(&L, &c);
    uint64_t evals = 0;
    /* Layer by layer in z: the nodes whose support reaches layer k are the active spans. */
    for (int k = 0; k <= c.nz && !c.overflow; k++) {
        while (next < nspan && spans[next].k0 <= k)
            act[nact++] = spans[next++];
        uint32_t w = 0;
        for (uint32_t q = 0; q < nact; q++)
            if (act[q].k1 >= k)
                act[w++] = act[q];
        nact = w;
        evals += mc_layer(&c, k, act, nact, L.B, L.A, L.v1);
        mc_layer_edges(&c, k, L.v1, L.ex1, L.ey1);
        if (k > 0)
            mc_slab(&c, k, &L);
        mc_layers_advance(&L);
    }
    mc_layers_free(&L);
    free(act);
    free(spans);
    core_grid_destroy(grid);
    if (stats) {
        stats->dims[0] = c.nx;
        stats->dims[1] = c.ny;
        stats->dims[2] = c.nz;
        stats->h = c.h;
        stats->kernel_evals = evals;
    }
    if (c.overflow) {
        mesh_tris_clear(out);
        return -E2BIG;
    }
    return 0;
}
