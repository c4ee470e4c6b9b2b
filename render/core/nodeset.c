/* nodeset.c: the node set the renderers draw (nodeset.h), built from a frame or a node file.
 *
 * Invariants kept by every mutator: count <= capacity, bounds_min/max enclose every node's
 * support ball B(p_i, R_i) (all zero for an empty scene) and attr_min/max bracket every
 * attribute. Every node that enters passes rc_node_valid (finite floats, coordinates and
 * radii within NF_VALUE_MAX, radius >= NF_RADIUS_MIN, strength > 0), so nothing downstream
 * meets inf - inf or a zero radius. Node files are read in nodeset_file.c.
 */
#include "nodeset.h"

#include "field_spec.h"

#include "nodefile.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

rc_scene *rc_scene_create(void)
{
    rc_scene *s = xcalloc(1, sizeof *s);
    s->threshold = 0.5f;
    s->field = RC_FIELD_BOUNDED;
    return s;
}

void rc_scene_destroy(rc_scene *s)
{
    if (!s)
        return;
    free(s->nodes);
    free(s);
}

void rc_scene_clear(rc_scene *s)
{
    s->count = 0;
    rc_scene_update_bounds(s);
}

static void scene_reserve(rc_scene *s, uint32_t n)
{
    if (n <= s->capacity)
        return;
    uint32_t cap = xgrow_capacity(s->capacity, n, 64);
    s->nodes = xrealloc_array(s->nodes, cap, sizeof *s->nodes);
    s->capacity = cap;
}

static void scene_grow_bounds(rc_scene *s, const rc_node *n, int first)
{
    const float p[3] = {n->x, n->y, n->z};
    for (int k = 0; k < 3; k++) {
        float lo = p[k] - n->r, hi = p[k] + n->r;
        if (first || lo < s->bounds_min[k])
            s->bounds_min[k] = lo;
        if (first || hi > s->bounds_max[k])
            s->bounds_max[k] = hi;
    }
    if (first || n->attr < s->attr_min)
        s->attr_min = n->attr;
    if (first || n->attr > s->attr_max)
        s->attr_max = n->attr;
}

void rc_scene_update_bounds(rc_scene *s)
{
    for (int k = 0; k < 3; k++)
        s->bounds_min[k] = s->bounds_max[k] = 0.0f;
    s->attr_min = s->attr_max = 0.0f;
    for (uint32_t i = 0; i < s->count; i++)
        scene_grow_bounds(s, &s->nodes[i], i == 0);
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
}

int rc_node_valid(float x, float y, float z, float r, float strength, float attr)
{
    const double lim = NF_VALUE_MAX;
    return isfinite(x) && isfinite(y) && isfinite(z) && isfinite(attr) && fabs((double)x) <= lim &&
           fabs((double)y) <= lim && fabs((double)z) <= lim && r >= NF_RADIUS_MIN && r <= lim &&
           strength > 0.0f && strength <= lim;
}

int rc_scene_add(rc_scene *s, float x, float y, float z, float r, float strength, float attr)
{
    if (!rc_node_valid(x, y, z, r, strength, attr))
        return -EINVAL;
    scene_reserve(s, s->count + 1);
    rc_node *n = &s->nodes[s->count];
    *n = (rc_node){.x = x, .y = y, .z = z, .r = r, .s = strength, .attr = attr};
    scene_grow_bounds(s, n, s->count == 0);
    s->count++;
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
    return 0;
}

int rc_scene_from_frame(rc_scene *s, const frame *f)
{
    uint32_t n = f->hdr.node_count;
    int has_attr = (f->hdr.flags & FRAME_FLAG_ATTR) != 0;
    if (!(f->hdr.threshold > 0.0f) || !isfinite(f->hdr.threshold))
        return -EINVAL;
    for (uint32_t i = 0; i < n; i++) {
        const frame_node *fn = &f->nodes[i];
        if (!rc_node_valid(fn->x, fn->y, fn->z, fn->r, f->hdr.strength,
                           has_attr ? f->attr[i] : 0.0f))
            return -EINVAL;
    }
    scene_reserve(s, n);
    for (uint32_t i = 0; i < n; i++) {
        const frame_node *fn = &f->nodes[i];
        s->nodes[i] = (rc_node){.x = fn->x,
                                .y = fn->y,
                                .z = fn->z,
                                .r = fn->r,
                                .s = f->hdr.strength,
                                .attr = has_attr ? f->attr[i] : 0.0f};
    }
    s->count = n;
    s->threshold = f->hdr.threshold;
    rc_scene_update_bounds(s);
    int has_domain = 0;
    for (int k = 0; k < 3; k++)
        if (f->hdr.bounds_max[k] > f->hdr.bounds_min[k])
            has_domain = 1;
    if (has_domain)
        for (int k = 0; k < 3; k++) {
            s->domain_min[k] = f->hdr.bounds_min[k];
            s->domain_max[k] = f->hdr.bounds_max[k];
        }
    return 0;
}

double rc_iso_radius(double R, double s, double T)
{
    return fs_iso_radius(R, s, T);
}

double rc_node_ball_radius(const rc_scene *s, const rc_node *n)
{
    if (s->field == RC_FIELD_CLASSIC)
        return n->r;
    return rc_iso_radius(n->r, n->s, s->threshold);
}
