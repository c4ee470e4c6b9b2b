/* nodeset.c: the node set the renderers draw (nodeset.h), built from a frame or a node file.
 *
 * Invariants kept by every mutator: count <= capacity, bounds_min/max enclose every node's
 * support ball B(p_i, R_i) (all zero for an empty scene) and attr_min/max bracket every
 * attribute. Every node that enters passes core_node_valid (finite floats, coordinates and
 * radii within NF_VALUE_MAX, radius >= NF_RADIUS_MIN, strength > 0), so nothing downstream
 * meets inf - inf or a zero radius. With kernels, core_nodeset_update_bounds keeps each one's
 * reach (reach[0..reach_count)), and core_nodeset_reach checks it against the current matrix
 * before it hands it on. Node files are read in nodeset_file.c.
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

core_nodeset *core_nodeset_create(void)
{
    core_nodeset *s = xcalloc(1, sizeof *s);
    s->threshold = 0.5f;
    s->field = CORE_FIELD_BOUNDED;
    return s;
}

void core_nodeset_destroy(core_nodeset *s)
{
    if (!s)
        return;
    free(s->nodes);
    free(s->aniso);
    free(s->reach);
    free(s);
}

void core_nodeset_clear(core_nodeset *s)
{
    s->count = 0;
    core_nodeset_update_bounds(s);
}

static void scene_reserve(core_nodeset *s, uint32_t n)
{
    if (n <= s->capacity)
        return;
    uint32_t cap = xgrow_capacity(s->capacity, n, 64);
    s->nodes = xrealloc_array(s->nodes, cap, sizeof *s->nodes);
    s->capacity = cap;
}

/* Grows the bounds by node n's support, the sphere of radius reach, and the home box by the
 * sphere of its radius r. */
static void scene_grow_bounds(core_nodeset *s, const core_node *n, float reach, int first)
{
    const float p[3] = {n->x, n->y, n->z};
    for (int k = 0; k < 3; k++) {
        float lo = p[k] - reach, hi = p[k] + reach;
        if (first || lo < s->bounds_min[k])
            s->bounds_min[k] = lo;
        if (first || hi > s->bounds_max[k])
            s->bounds_max[k] = hi;
        if (first || p[k] - n->r < s->home_min[k])
            s->home_min[k] = p[k] - n->r;
        if (first || p[k] + n->r > s->home_max[k])
            s->home_max[k] = p[k] + n->r;
    }
    if (first || n->attr < s->attr_min)
        s->attr_min = n->attr;
    if (first || n->attr > s->attr_max)
        s->attr_max = n->attr;
}

void core_nodeset_update_bounds(core_nodeset *s)
{
    for (int k = 0; k < 3; k++)
        s->bounds_min[k] = s->bounds_max[k] = s->home_min[k] = s->home_max[k] = 0.0f;
    s->attr_min = s->attr_max = 0.0f;
    int aniso = s->has_aniso && s->aniso;
    s->reach_count = 0;
    if (aniso && s->reach_cap < s->count) {
        uint32_t cap = s->capacity > s->count ? s->capacity : s->count;
        s->reach = xrealloc_array(s->reach, cap, sizeof *s->reach);
        s->reach_cap = cap;
    }
    for (uint32_t i = 0; i < s->count; i++) {
        /* an anisotropic support lies in the sphere of fs_aniso_reach, rounded up to float;
         * the reach is kept for the renderers (core_nodeset_reach) */
        float reach = s->nodes[i].r;
        if (aniso) {
            double q = fs_aniso_reach(s->aniso + 6 * (size_t)i);
            s->reach[i] = q;
            reach = nextafterf((float)q, INFINITY);
        }
        scene_grow_bounds(s, &s->nodes[i], reach, i == 0);
    }
    s->reach_count = aniso ? s->count : 0;
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
}

double core_nodeset_reach(const core_nodeset *s, uint32_t i)
{
    const float *g = s->aniso + 6 * (size_t)i;
    if (i < s->reach_count) {
        /* the kept reach q still bounds the support when lambda_min(G G) > 1 / q^2, the test
         * fs_aniso_reach certifies its own value with (a matrix changed without a new
         * core_nodeset_update_bounds fails it unless q still holds) */
        double q = s->reach[i], m[6];
        fs_aniso_gram(g, m);
        if (q > 0.0 && fs_sym_pd_shifted(m, 1.0 / (q * q)))
            return q;
    }
    return fs_aniso_reach(g);
}

int core_node_valid(float x, float y, float z, float r, float strength, float attr)
{
    const double lim = NF_VALUE_MAX;
    return isfinite(x) && isfinite(y) && isfinite(z) && isfinite(attr) && fabs((double)x) <= lim &&
           fabs((double)y) <= lim && fabs((double)z) <= lim && r >= NF_RADIUS_MIN && r <= lim &&
           strength > 0.0f && strength <= lim;
}

int core_nodeset_add(core_nodeset *s, float x, float y, float z, float r, float strength,
                     float attr)
{
    if (!core_node_valid(x, y, z, r, strength, attr))
        return -EINVAL;
    scene_reserve(s, s->count + 1);
    s->has_aniso = 0; /* a node added by hand has no kernel matrix: the set is isotropic */
    s->reach_count = 0;
    core_node *n = &s->nodes[s->count];
    *n = (core_node){.x = x, .y = y, .z = z, .r = r, .s = strength, .attr = attr};
    scene_grow_bounds(s, n, n->r, s->count == 0);
    s->count++;
    memcpy(s->domain_min, s->bounds_min, sizeof s->domain_min);
    memcpy(s->domain_max, s->bounds_max, sizeof s->domain_max);
    return 0;
}

void core_nodeset_set_aniso(core_nodeset *s, const float *g)
{
    s->has_aniso = g != NULL;
    if (g) {
        s->aniso = xrealloc_array(s->aniso, s->capacity ? s->capacity : 1, 6 * sizeof *s->aniso);
        memcpy(s->aniso, g, (size_t)s->count * 6 * sizeof *s->aniso);
    }
    core_nodeset_update_bounds(s);
}

void core_nodeset_set_clip(core_nodeset *s, const float lo[3], const float hi[3])
{
    s->has_clip = lo != NULL;
    for (int k = 0; k < 3; k++) {
        s->clip_min[k] = lo ? lo[k] : 0.0f;
        s->clip_max[k] = lo ? hi[k] : 0.0f;
    }
}

int core_nodeset_clip_outside(const core_nodeset *s, const double x[3])
{
    if (!s->has_clip)
        return 0;
    for (int k = 0; k < 3; k++)
        if (!(x[k] >= s->clip_min[k] && x[k] <= s->clip_max[k]))
            return 1;
    return 0;
}

int core_nodeset_clip_range(const core_nodeset *s, const double o[3], const double d[3], double *lo,
                            double *hi, double face[3])
{
    *lo = 0.0;
    *hi = INFINITY;
    face[0] = face[1] = face[2] = 0.0;
    if (!s->has_clip)
        return 1;
    int k_in = 0;
    double tin = -INFINITY;
    for (int k = 0; k < 3; k++) {
        double ta = ((double)s->clip_min[k] - o[k]) / d[k],
               tb = ((double)s->clip_max[k] - o[k]) / d[k];
        if (d[k] == 0.0) { /* parallel: inside the slab or never */
            if (!(o[k] >= s->clip_min[k] && o[k] <= s->clip_max[k]))
                return 0;
            continue;
        }
        double tn = fmin(ta, tb), tf = fmax(ta, tb);
        if (tn > tin) {
            tin = tn;
            k_in = k;
        }
        *hi = fmin(*hi, tf);
    }
    *lo = fmax(tin, 0.0);
    face[k_in] = d[k_in] > 0.0 ? -1.0 : 1.0;
    return *hi > *lo;
}

void core_nodeset_set_domain(core_nodeset *s, const float lo[3], const float hi[3])
{
    for (int k = 0; k < 3; k++) {
        s->domain_min[k] = lo[k];
        s->domain_max[k] = hi[k];
        s->home_min[k] = s->count ? fminf(s->home_min[k], lo[k]) : lo[k];
        s->home_max[k] = s->count ? fmaxf(s->home_max[k], hi[k]) : hi[k];
    }
}

int core_nodeset_from_frame(core_nodeset *s, const frame *f)
{
    uint32_t n = f->hdr.node_count;
    if (!(f->hdr.threshold > 0.0f) || !isfinite(f->hdr.threshold))
        return -EINVAL;
    for (uint32_t i = 0; i < n; i++) {
        const frame_node *fn = &f->nodes[i];
        if (!core_node_valid(fn->x, fn->y, fn->z, fn->r, f->hdr.strength, 0.0f))
            return -EINVAL;
    }
    scene_reserve(s, n);
    for (uint32_t i = 0; i < n; i++) {
        const frame_node *fn = &f->nodes[i];
        s->nodes[i] =
            (core_node){.x = fn->x, .y = fn->y, .z = fn->z, .r = fn->r, .s = f->hdr.strength};
    }
    s->count = n;
    core_nodeset_colour(s, f); /* cannot fail: the counts agree */
    const frame_array *g = frame_array_find(f, FRAME_ARRAY_ANISO);
    s->has_aniso = g && g->components == 6;
    if (s->has_aniso) {
        s->aniso = xrealloc_array(s->aniso, s->capacity, 6 * sizeof *s->aniso);
        memcpy(s->aniso, g->data, (size_t)n * 6 * sizeof *s->aniso);
    }
    s->count = n;
    s->threshold = f->hdr.threshold;
    core_nodeset_update_bounds(s);
    int has_domain = 0;
    for (int k = 0; k < 3; k++)
        if (f->hdr.bounds_max[k] > f->hdr.bounds_min[k])
            has_domain = 1;
    if (has_domain)
        core_nodeset_set_domain(s, f->hdr.bounds_min, f->hdr.bounds_max);
    return 0;
}

int core_nodeset_colour(core_nodeset *s, const frame *f)
{
    uint32_t n = s->count;
    if (f->hdr.node_count != n)
        return -EINVAL;
    /* attr: the quantity asked for, else the frame's first, else none */
    char name[FRAME_NAME_MAX] = "", unit[FRAME_UNIT_MAX] = "";
    s->quantity_count = frame_quantity_list(f, s->quantities, FRAME_MAX_ARRAYS + 1);
    if (s->quantity_count > FRAME_MAX_ARRAYS + 1)
        s->quantity_count = FRAME_MAX_ARRAYS + 1;
    for (int q = 0; q < s->quantity_count; q++) {
        const frame_array *a = frame_array_find(f, s->quantities[q]);
        if (!a && !strcmp(s->quantities[q], "speed"))
            a = frame_array_find(f, FRAME_ARRAY_VELOCITY);
        s->quantity_components[q] = a ? (uint8_t)a->components : 1;
    }
    if (s->colour_by[0] && frame_quantity(f, s->colour_by, NULL, NULL) == 0)
        snprintf(name, sizeof name, "%s", s->colour_by);
    else if (s->quantity_count > 0)
        snprintf(name, sizeof name, "%s", s->quantities[0]);
    float *attr = NULL;
    if (name[0]) {
        attr = xmalloc_array(n ? n : 1, sizeof *attr);
        if (frame_quantity(f, name, attr, unit)) {
            free(attr);
            attr = NULL;
            name[0] = 0;
        }
    }
    for (uint32_t i = 0; i < n; i++)
        s->nodes[i].attr = attr && isfinite(attr[i]) ? attr[i] : 0.0f;
    free(attr);
    snprintf(s->attr_name, sizeof s->attr_name, "%s", name);
    snprintf(s->attr_unit, sizeof s->attr_unit, "%s", unit);
    s->attr_min = s->attr_max = 0.0f; /* the range only: bounds and domain stay */
    for (uint32_t i = 0; i < n; i++) {
        float a = s->nodes[i].attr;
        if (i == 0 || a < s->attr_min)
            s->attr_min = a;
        if (i == 0 || a > s->attr_max)
            s->attr_max = a;
    }
    return 0;
}

double core_iso_radius(double R, double s, double T)
{
    return fs_iso_radius(R, s, T);
}

double core_node_ball_radius(const core_nodeset *s, const core_node *n)
{
    double R = n->r;
    if (s->has_aniso && s->aniso && n >= s->nodes && n < s->nodes + s->count)
        R = core_nodeset_reach(s, (uint32_t)(n - s->nodes));
    if (s->field == CORE_FIELD_CLASSIC)
        return R;
    return core_iso_radius(R, n->s, s->threshold);
}

int core_nodeset_quantity_components(const core_nodeset *s, const char *name)
{
    for (int q = 0; q < s->quantity_count; q++)
        if (!strcmp(s->quantities[q], name))
            return s->quantity_components[q];
    for (int q = 0; q < s->quantity_count && !strcmp(name, FRAME_ARRAY_VELOCITY); q++)
        if (!strcmp(s->quantities[q], "speed") && s->quantity_components[q] > 1)
            return s->quantity_components[q]; /* velocity listed as its speed */
    return 0;
}

void core_nodeset_quantities_describe(const core_nodeset *s, char *buf, size_t cap)
{
    size_t n = 0;
    buf[0] = '\0';
    for (int q = 0; q < s->quantity_count && n + 1 < cap; q++) {
        const char *name = s->quantities[q];
        int c = s->quantity_components[q];
        /* a vector is coloured by its length; its components by NAME[k] */
        const char *arr = strcmp(name, "speed") || c < 2 ? name : FRAME_ARRAY_VELOCITY;
        int k = c > 1 ? snprintf(buf + n, cap - n, "%s%s (|%s|, or %s[0..%d])", q ? ", " : "", name,
                                 arr, arr, c - 1)
                      : snprintf(buf + n, cap - n, "%s%s", q ? ", " : "", name);
        n = k < 0 ? n : n + (size_t)k < cap ? n + (size_t)k : cap - 1;
    }
    if (!s->quantity_count)
        snprintf(buf, cap, "none");
}
