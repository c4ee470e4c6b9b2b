/* frame_fill.c: world -> frame, with the R and T choice explained in frame_fill.h.
 * The frame is validated after filling, so a NaN anywhere in the state is caught here even
 * if the step's own checks were bypassed (a test pokes a NaN in between). */
#include "frame_fill.h"

#include <math.h>

void sph_frame_params(float spacing, float *radius, float *threshold)
{
    *radius = SPH_FRAME_RADIUS_FACTOR * spacing;
    *threshold = SPH_FRAME_THRESHOLD;
}

int sph_frame_fill(frame *f, const sph_world *w, uint64_t seq, uint32_t attr_kind,
                   uint32_t *bad_node)
{
    frame_reserve(f, w->n);
    float radius, threshold;
    sph_frame_params(w->params.spacing, &radius, &threshold);
    frame_header *h = &f->hdr;
    h->version = FRAME_VERSION;
    h->flags = FRAME_FLAG_ATTR;
    h->seq = seq;
    h->step = w->step;
    h->time = w->time;
    h->node_count = w->n;
    if (attr_kind != FRAME_ATTR_DENSITY && attr_kind != FRAME_ATTR_PRESSURE)
        attr_kind = FRAME_ATTR_SPEED;
    h->attr_kind = attr_kind;
    h->threshold = threshold;
    h->radius = radius;
    h->strength = 1.0f;
    for (int a = 0; a < 3; a++) {
        h->bounds_min[a] = w->tank.min[a];
        h->bounds_max[a] = w->tank.max[a];
    }
    for (uint32_t i = 0; i < w->n; i++) {
        const float *x = w->x + 3 * (size_t)i, *v = w->v + 3 * (size_t)i;
        f->nodes[i] = (frame_node){x[0], x[1], x[2], radius};
        if (attr_kind == FRAME_ATTR_DENSITY)
            f->attr[i] = w->rho[i];
        else if (attr_kind == FRAME_ATTR_PRESSURE)
            f->attr[i] = w->p[i];
        else
            f->attr[i] = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    return frame_validate(f, bad_node);
}
