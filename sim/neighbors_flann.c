/* neighbors_flann.c: neighbour lists from FLANN's exact single kd-tree.
 *
 * Facts this relies on (measured, docs/design.md section 6): only FLANN_INDEX_KDTREE_SINGLE is
 * exact in 3D; flann_radius_search takes the SQUARED radius; max_nn silently truncates the
 * result, so a query that returns exactly max_nn hits is redone with a buffer twice as large
 * (counted in regrows); cores = 1 from our own threads beats FLANN's OpenMP (cores = 0);
 * leaf_max_size 10 is faster than the default 4. Link with -lflann alone.
 *
 * The tree is rebuilt from scratch at every list build (a few ms for 10 k points) and freed
 * after the queries: FLANN may keep a pointer to the points, which change afterwards.
 * FLANN's own radius test is dist < r^2 on its own float sum; a pair at |x_i - x_j| = r
 * within rounding may be classed differently from the grid (test_sim_neighbors allows that
 * band and nothing else). Self (j == i) is dropped; each list is sorted by index. */
#include "neighbors.h"

#include "xalloc.h"

#include <errno.h>
#include <flann/flann.h>
#include <stdlib.h>

#define FL_MAX_THREADS 64

typedef struct fl_scratch {
    int *idx;
    float *dist;
    int cap;
    struct FLANNParameters params;
} fl_scratch;

typedef struct fl_impl {
    flann_index_t index;
    const float *pos;
    uint32_t n;
    float radius2;
    int nthreads;
    fl_scratch sc[FL_MAX_THREADS];
    uint64_t regrows[FL_MAX_THREADS];
    struct FLANNParameters build_params;
} fl_impl;

static void *fl_create(void)
{
    fl_impl *f = xcalloc(1, sizeof *f);
    f->build_params = DEFAULT_FLANN_PARAMETERS;
    f->build_params.algorithm = FLANN_INDEX_KDTREE_SINGLE;
    f->build_params.leaf_max_size = 10;
    f->build_params.cores = 1;
    f->build_params.checks = FLANN_CHECKS_UNLIMITED;
    f->build_params.sorted = 0;
    f->build_params.max_neighbors = -1;
    f->build_params.log_level = FLANN_LOG_NONE;
    for (int t = 0; t < FL_MAX_THREADS; t++)
        f->sc[t].params = f->build_params;
    return f;
}

static void fl_finish(void *impl)
{
    fl_impl *f = impl;
    if (f->index) {
        flann_free_index(f->index, &f->build_params);
        f->index = NULL;
    }
}

static void fl_destroy(void *impl)
{
    fl_impl *f = impl;
    if (!f)
        return;
    fl_finish(f);
    for (int t = 0; t < FL_MAX_THREADS; t++) {
        free(f->sc[t].idx);
        free(f->sc[t].dist);
    }
    free(f);
}

static int fl_prepare(void *impl, const float *pos, uint32_t n, float radius, int nthreads)
{
    fl_impl *f = impl;
    if (nthreads > FL_MAX_THREADS || n > (uint32_t)INT32_MAX)
        return -EINVAL;
    fl_finish(f);
    float speedup = 0.0f;
    f->index = flann_build_index((float *)pos, (int)n, 3, &speedup, &f->build_params);
    if (!f->index)
        return -ENOMEM;
    f->pos = pos;
    f->n = n;
    f->radius2 = radius * radius;
    f->nthreads = nthreads;
    return 0;
}

static void fl_scratch_grow(fl_scratch *sc, int cap)
{
    sc->cap = cap;
    sc->idx = xrealloc_array(sc->idx, (size_t)cap, sizeof *sc->idx);
    sc->dist = xrealloc_array(sc->dist, (size_t)cap, sizeof *sc->dist);
}

static int fl_query(void *impl, int t, uint32_t i, sph_nb_vec *out)
{
    fl_impl *f = impl;
    fl_scratch *sc = &f->sc[t];
    if (sc->cap == 0)
        fl_scratch_grow(sc, 128);
    int got;
    for (;;) {
        got = flann_radius_search(f->index, (float *)(f->pos + 3 * (size_t)i), sc->idx, sc->dist,
                                  sc->cap, f->radius2, &sc->params);
        if (got < 0)
            return -EIO;
        if (got < sc->cap)
            break;
        /* Exactly cap hits: the result may have been cut short. Redo with room to spare. */
        f->regrows[t]++;
        if (sc->cap > (1 << 24))
            return -E2BIG;
        fl_scratch_grow(sc, sc->cap * 2);
    }
    size_t first = out->n;
    for (int k = 0; k < got; k++) {
        int j = sc->idx[k];
        if (j < 0 || (uint32_t)j >= f->n)
            return -EIO;
        if ((uint32_t)j != i)
            sph_nb_vec_push(out, (uint32_t)j);
    }
    sph_nb_vec_sort_tail(out, first);
    return 0;
}

static uint64_t fl_regrows(const void *impl)
{
    const fl_impl *f = impl;
    uint64_t s = 0;
    for (int t = 0; t < FL_MAX_THREADS; t++)
        s += f->regrows[t];
    return s;
}

const sph_nb_backend sph_nb_flann_backend = {
    .create = fl_create,
    .destroy = fl_destroy,
    .prepare = fl_prepare,
    .query = fl_query,
    .finish = fl_finish,
    .regrows = fl_regrows,
};
