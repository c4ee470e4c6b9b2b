/* frame.c: encode, decode and validate frames (the contract is in frame.h).
 *
 * The wire form is defined little-endian; every host blobcast targets is little-endian, so
 * fields are copied with memcpy and the byte-order probe lives in the ring header. decode
 * reads each byte of the input once, into the caller's memory, and validates the copy:
 * the input may be shared memory another process is writing. */
#include "frame.h"

#include "bc_assert.h"
#include "xalloc.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FRAME_ERROR_CHECK(name, value, msg) BC_ERROR_CHECK(BC_ERR_FRAME, name, value)
FRAME_ERRORS(FRAME_ERROR_CHECK)

const char *frame_strerror(int err)
{
    switch (err) {
        FRAME_ERRORS(BC_ERROR_CASE)
    default:
        return "unknown frame error";
    }
}

frame *frame_create(uint32_t capacity)
{
    if (capacity > FRAME_MAX_NODES)
        capacity = FRAME_MAX_NODES;
    frame *f = xcalloc(1, sizeof *f);
    f->hdr.version = FRAME_VERSION;
    f->hdr.minor = FRAME_MINOR;
    f->hdr.threshold = 0.5f;
    f->hdr.radius = 1.0f;
    f->hdr.strength = 1.0f;
    f->capacity = capacity;
    f->nodes = xmalloc_array(capacity ? capacity : 1, sizeof *f->nodes);
    return f;
}

void frame_destroy(frame *f)
{
    if (!f)
        return;
    frame_arrays_clear(f);
    free(f->nodes);
    free(f);
}

static size_t array_floats_for(const frame_array *a, uint32_t cap)
{
    return (size_t)a->components * (cap ? cap : 1);
}

void frame_reserve(frame *f, uint32_t n)
{
    if (n <= f->capacity)
        return;
    uint32_t cap = xgrow_capacity(f->capacity, n, 16);
    f->nodes = xrealloc_array(f->nodes, cap, sizeof *f->nodes);
    for (uint32_t k = 0; k < f->array_count; k++)
        f->arrays[k].data =
            xrealloc_array(f->arrays[k].data, array_floats_for(&f->arrays[k], cap), 4);
    f->capacity = cap;
}

void frame_copy(frame *dst, const frame *src)
{
    uint32_t n = src->hdr.node_count;
    frame_reserve(dst, n);
    dst->hdr = src->hdr;
    memcpy(dst->nodes, src->nodes, (size_t)n * sizeof *dst->nodes);
    frame_arrays_clear(dst);
    for (uint32_t k = 0; k < src->array_count; k++) {
        const frame_array *a = &src->arrays[k];
        float *d;
        int rc = frame_array_add(dst, a->name, a->unit, a->components, &d);
        BC_ASSERT(rc == 0); /* src's arrays were accepted by the same rules */
        memcpy(d, a->data, (size_t)n * a->components * 4);
    }
}

void frame_compute_bounds(frame *f)
{
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (uint32_t i = 0; i < f->hdr.node_count; i++) {
        const frame_node *n = &f->nodes[i];
        float p[3] = {n->x, n->y, n->z};
        for (int a = 0; a < 3; a++) {
            float l = p[a] - n->r, h = p[a] + n->r;
            if (i == 0 || l < lo[a])
                lo[a] = l;
            if (i == 0 || h > hi[a])
                hi[a] = h;
        }
    }
    memcpy(f->hdr.bounds_min, lo, sizeof lo);
    memcpy(f->hdr.bounds_max, hi, sizeof hi);
}

/* ---- per-node arrays ---- */

int frame_array_name_ok(const char *name)
{
    size_t n = name ? strlen(name) : 0;
    if (n == 0 || n >= FRAME_NAME_MAX)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = name[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '.' || c == ':' || c == '-'))
            return 0;
    }
    return 1;
}

/* A unit is printable ASCII without quotes, so that it goes into CSV headers and VTK
 * comments as it is. */
static int unit_ok(const char *unit)
{
    size_t n = strlen(unit);
    if (n >= FRAME_UNIT_MAX)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (unit[i] < 0x21 || unit[i] > 0x7e || unit[i] == '"' || unit[i] == ',')
            return 0;
    return 1;
}

static uint32_t frame_floats(const frame *f)
{
    uint32_t t = 0;
    for (uint32_t k = 0; k < f->array_count; k++)
        t += f->arrays[k].components;
    return t;
}

const frame_array *frame_array_find(const frame *f, const char *name)
{
    for (uint32_t k = 0; k < f->array_count; k++)
        if (!strcmp(f->arrays[k].name, name))
            return &f->arrays[k];
    return NULL;
}

int frame_array_add(frame *f, const char *name, const char *unit, uint32_t components, float **data)
{
    if (!unit)
        unit = "";
    if (!frame_array_name_ok(name) || !unit_ok(unit) || components < 1 ||
        components > FRAME_ARRAY_MAX_COMPONENTS)
        return FRAME_E_ARRAY;
    frame_array *a = (frame_array *)frame_array_find(f, name);
    uint32_t others = frame_floats(f) - (a ? a->components : 0);
    if (others + components > FRAME_MAX_ARRAY_FLOATS || (!a && f->array_count == FRAME_MAX_ARRAYS))
        return FRAME_E_ARRAY;
    if (!a) {
        a = &f->arrays[f->array_count++];
        memset(a, 0, sizeof *a);
        snprintf(a->name, sizeof a->name, "%s", name);
    }
    if (a->components != components || !a->data) {
        a->components = components;
        free(a->data);
        a->data = xcalloc(array_floats_for(a, f->capacity), 4);
    }
    snprintf(a->unit, sizeof a->unit, "%s", unit);
    if (data)
        *data = a->data;
    return 0;
}

void frame_array_remove(frame *f, const char *name)
{
    frame_array *a = (frame_array *)frame_array_find(f, name);
    if (!a)
        return;
    free(a->data);
    uint32_t k = (uint32_t)(a - f->arrays);
    memmove(a, a + 1, (f->array_count - k - 1) * sizeof *a);
    f->array_count--;
}

void frame_arrays_clear(frame *f)
{
    for (uint32_t k = 0; k < f->array_count; k++)
        free(f->arrays[k].data);
    f->array_count = 0;
}

int frame_quantity(const frame *f, const char *name, float *out, char *unit)
{
    uint32_t n = f->hdr.node_count;
    char base[FRAME_NAME_MAX];
    int comp = -1;
    const char *br = strchr(name, '[');
    if (br) {
        size_t bl = (size_t)(br - name);
        char *end;
        long k = strtol(br + 1, &end, 10);
        if (bl == 0 || bl >= sizeof base || end == br + 1 || strcmp(end, "]") || k < 0 ||
            k >= FRAME_ARRAY_MAX_COMPONENTS)
            return -ENOENT;
        memcpy(base, name, bl);
        base[bl] = 0;
        comp = (int)k;
    } else {
        snprintf(base, sizeof base, "%s", name);
    }
    const frame_array *a = frame_array_find(f, base);
    if (!a && comp < 0 && !strcmp(base, "speed"))
        a = frame_array_find(f, FRAME_ARRAY_VELOCITY);
    if (!a || (comp >= 0 && (uint32_t)comp >= a->components))
        return -ENOENT;
    if (unit)
        snprintf(unit, FRAME_UNIT_MAX, "%s", a->unit);
    if (!out)
        return 0;
    uint32_t c = a->components;
    for (uint32_t i = 0; i < n; i++) {
        const float *v = a->data + (size_t)i * c;
        if (comp >= 0) {
            out[i] = v[comp];
        } else if (c == 1) {
            out[i] = v[0];
        } else {
            double s = 0;
            for (uint32_t k = 0; k < c; k++)
                s += (double)v[k] * v[k];
            out[i] = (float)sqrt(s);
        }
    }
    return 0;
}

int frame_quantity_list(const frame *f, char (*names)[FRAME_NAME_MAX], int max)
{
    int n = 0;
#define PUSH(s)                                                                                    \
    do {                                                                                           \
        if (n < max)                                                                               \
            snprintf(names[n], FRAME_NAME_MAX, "%s", (s));                                         \
        n++;                                                                                       \
    } while (0)
    if (frame_array_find(f, FRAME_ARRAY_VELOCITY) && !frame_array_find(f, "speed"))
        PUSH("speed");
    for (uint32_t k = 0; k < f->array_count; k++) {
        const frame_array *a = &f->arrays[k];
        if (!strcmp(a->name, FRAME_ARRAY_ANISO))
            continue;
        if (!strcmp(a->name, FRAME_ARRAY_VELOCITY) && !frame_array_find(f, "speed"))
            continue; /* it is "speed", first */
        PUSH(a->name);
    }
#undef PUSH
    return n;
}

/* ---- validation ---- */

static int frame_header_check(const frame_header *h)
{
    if (h->version != FRAME_VERSION && h->version != 1)
        return FRAME_E_VERSION;
    uint16_t known = h->version == 1 ? FRAME_FLAG_V1_ATTR : FRAME_FLAG_ARRAYS;
    if (h->flags & ~known)
        return FRAME_E_PARAM;
    if (h->node_count > FRAME_MAX_NODES)
        return FRAME_E_COUNT;
    if (h->array_count > FRAME_MAX_ARRAYS || h->array_floats > FRAME_MAX_ARRAY_FLOATS ||
        h->array_floats < h->array_count ||
        h->array_floats > h->array_count * FRAME_ARRAY_MAX_COMPONENTS ||
        ((h->flags & (FRAME_FLAG_ARRAYS | FRAME_FLAG_V1_ATTR)) != 0) != (h->array_count > 0))
        return FRAME_E_ARRAY;
    if (!isfinite(h->time) || !isfinite(h->threshold) || !isfinite(h->radius) ||
        !isfinite(h->strength))
        return FRAME_E_NONFINITE;
    for (int a = 0; a < 3; a++)
        if (!isfinite(h->bounds_min[a]) || !isfinite(h->bounds_max[a]))
            return FRAME_E_NONFINITE;
    if (!(h->radius > 0.0f))
        return FRAME_E_RADIUS;
    if (!(h->strength > 0.0f) || !(h->threshold > 0.0f) || !(h->threshold < h->strength))
        return FRAME_E_PARAM;
    for (int a = 0; a < 3; a++)
        if (h->bounds_min[a] > h->bounds_max[a])
            return FRAME_E_PARAM;
    return FRAME_OK;
}

static int node_check(const frame_node *n)
{
    if (!isfinite(n->x) || !isfinite(n->y) || !isfinite(n->z) || !isfinite(n->r))
        return FRAME_E_NONFINITE;
    if (!(n->r > 0.0f))
        return FRAME_E_RADIUS;
    return 0;
}

/* The eigenvalues of a symmetric 3x3 (double; the trigonometric closed form), ascending. */
static void sym3_eigenvalues(const double a[6], double e[3])
{
    double xx = a[0], xy = a[1], xz = a[2], yy = a[3], yz = a[4], zz = a[5];
    double p1 = xy * xy + xz * xz + yz * yz;
    double q = (xx + yy + zz) / 3.0;
    double p2 = (xx - q) * (xx - q) + (yy - q) * (yy - q) + (zz - q) * (zz - q) + 2.0 * p1;
    double p = sqrt(p2 / 6.0);
    if (!(p > 1e-300)) {
        e[0] = e[1] = e[2] = q;
        return;
    }
    double b[6] = {(xx - q) / p, xy / p, xz / p, (yy - q) / p, yz / p, (zz - q) / p};
    double det = b[0] * (b[3] * b[5] - b[4] * b[4]) - b[1] * (b[1] * b[5] - b[4] * b[2]) +
                 b[2] * (b[1] * b[4] - b[3] * b[2]);
    double r = det / 2.0;
    r = r < -1.0 ? -1.0 : r > 1.0 ? 1.0 : r;
    double phi = acos(r) / 3.0;
    e[2] = q + 2.0 * p * cos(phi);
    e[0] = q + 2.0 * p * cos(phi + 2.0943951023931954923);
    e[1] = 3.0 * q - e[0] - e[2];
}

/* 1 when the eigenvalues of a symmetric 3x3 surely pass frame_aniso_check, found without
 * them: every eigenvalue lies within sqrt(2/3) |A - m I|_F of m, the mean of the diagonal (a
 * traceless symmetric 3x3 has none beyond that), so lo = m - w > 0 with hi = m + w <= 0.999
 * kappa_max lo proves it positive definite with kappa <= 0.999 kappa_max. The closed form's
 * rounding (~1e-16 of the largest) cannot turn that into a refusal, so a matrix accepted here
 * is one sym3_eigenvalues accepts too; any other goes to it (the same verdict and message).
 * Exact for a kernel with two equal semi-axes in its smaller end; the round and mildly
 * stretched kernels of a fluid pass here, with no acos or cos (those were most of the
 * check: ~70 ms of a 1 M frame's fetch). */
static int sym3_surely_fine(const double a[6])
{
    double m = (a[0] + a[3] + a[5]) / 3.0, d0 = a[0] - m, d1 = a[3] - m, d2 = a[5] - m;
    double f2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * (a[1] * a[1] + a[2] * a[2] + a[4] * a[4]);
    double w = sqrt(f2 * (2.0 / 3.0)), lo = m - w, hi = m + w;
    return lo > 0.0 && hi <= 0.999 * (double)FRAME_ANISO_MAX_COND * lo;
}

int frame_aniso_check(const float g[6], char *why, size_t whylen)
{
    double a[6], e[3];
    for (int k = 0; k < 6; k++) {
        if (!isfinite(g[k])) {
            if (why)
                snprintf(why, whylen, "component %d is not finite", k);
            return FRAME_E_ANISO;
        }
        a[k] = g[k];
    }
    if (sym3_surely_fine(a))
        return 0;
    sym3_eigenvalues(a, e);
    /* Rounding in the closed form is ~1e-16 of the largest: a matrix whose smallest
     * eigenvalue is within 1e-9 of it is not told apart from singular. */
    double big = fabs(e[0]) > fabs(e[2]) ? fabs(e[0]) : fabs(e[2]);
    if (!(e[0] > 1e-9 * big)) {
        if (why)
            snprintf(why, whylen, "not positive definite (eigenvalues %.3g, %.3g, %.3g 1/m)", e[0],
                     e[1], e[2]);
        return FRAME_E_ANISO;
    }
    if (!(e[2] <= (double)FRAME_ANISO_MAX_COND * e[0] * (1.0 + 1e-6))) {
        if (why)
            snprintf(why, whylen, "condition number %.3g > %g", e[2] / e[0],
                     (double)FRAME_ANISO_MAX_COND);
        return FRAME_E_ANISO;
    }
    return 0;
}

/* The "aniso" array's checks (values known finite): 0, FRAME_E_ARRAY for a wrong component
 * count, or FRAME_E_ANISO with the first bad node in *bad. */
static int aniso_values_check(uint32_t components, const float *v, uint32_t n, uint32_t *bad)
{
    if (components != 6)
        return FRAME_E_ARRAY;
    for (uint32_t i = 0; i < n; i++)
        if (frame_aniso_check(v + 6 * (size_t)i, NULL, 0)) {
            *bad = i;
            return FRAME_E_ANISO;
        }
    return 0;
}

int frame_validate(const frame *f, uint32_t *bad_node)
{
    if (bad_node)
        *bad_node = UINT32_MAX;
    frame_header h = f->hdr;
    h.version = FRAME_VERSION; /* in memory a frame is current, whatever it was read from */
    h.array_count = (uint16_t)f->array_count;
    h.array_floats = (uint16_t)frame_floats(f);
    h.flags = f->array_count ? FRAME_FLAG_ARRAYS : 0;
    if (f->array_count > FRAME_MAX_ARRAYS || frame_floats(f) > FRAME_MAX_ARRAY_FLOATS)
        return FRAME_E_ARRAY;
    int rc = frame_header_check(&h);
    if (rc)
        return rc;
    if (f->hdr.node_count > f->capacity)
        return FRAME_E_COUNT;
    for (uint32_t i = 0; i < f->hdr.node_count; i++) {
        int bad = node_check(&f->nodes[i]);
        if (bad) {
            if (bad_node)
                *bad_node = i;
            return bad;
        }
    }
    for (uint32_t k = 0; k < f->array_count; k++) {
        const frame_array *a = &f->arrays[k];
        if (!frame_array_name_ok(a->name) || !unit_ok(a->unit) || a->components < 1 ||
            a->components > FRAME_ARRAY_MAX_COMPONENTS)
            return FRAME_E_ARRAY;
        for (uint32_t j = 0; j < k; j++)
            if (!strcmp(f->arrays[j].name, a->name))
                return FRAME_E_ARRAY;
        size_t m = (size_t)f->hdr.node_count * a->components;
        for (size_t i = 0; i < m; i++)
            if (!isfinite(a->data[i])) {
                if (bad_node)
                    *bad_node = (uint32_t)(i / a->components);
                return FRAME_E_NONFINITE;
            }
    }
    const frame_array *g = frame_array_find(f, FRAME_ARRAY_ANISO);
    if (g) {
        uint32_t bad = UINT32_MAX;
        int rc = aniso_values_check(g->components, g->data, f->hdr.node_count, &bad);
        if (rc && bad_node)
            *bad_node = bad;
        return rc;
    }
    return FRAME_OK;
}

/* ---- wire form ---- */

size_t frame_wire_size(uint32_t n, uint32_t arrays, uint32_t floats)
{
    return FRAME_HEADER_SIZE + (size_t)n * sizeof(frame_node) +
           (size_t)arrays * FRAME_ARRAY_DESC_SIZE + (size_t)n * floats * 4;
}

size_t frame_encoded_size(const frame *f)
{
    return frame_wire_size(f->hdr.node_count, f->array_count, frame_floats(f));
}

size_t frame_wire_max(void)
{
    return frame_wire_size(FRAME_MAX_NODES, FRAME_MAX_ARRAYS, FRAME_MAX_ARRAY_FLOATS);
}

/* Version 1's layout: the attribute after the nodes. */
static size_t frame_v1_size(const frame_header *h)
{
    return FRAME_HEADER_SIZE + (size_t)h->node_count * (sizeof(frame_node) + 4 * h->array_count);
}

static size_t header_wire_size(const frame_header *h)
{
    return h->version == 1 ? frame_v1_size(h)
                           : frame_wire_size(h->node_count, h->array_count, h->array_floats);
}

#define PUT(off, v) memcpy(b + (off), &(v), sizeof(v))
#define GET(off, v) memcpy(&(v), b + (off), sizeof(v))

long frame_encode(const frame *f, void *buf, size_t cap)
{
    frame_header h = f->hdr;
    h.version = FRAME_VERSION;
    h.minor = FRAME_MINOR;
    h.array_count = (uint16_t)f->array_count;
    h.array_floats = (uint16_t)frame_floats(f);
    h.flags = f->array_count ? FRAME_FLAG_ARRAYS : 0;
    size_t need = frame_encoded_size(f);
    if (cap < need)
        return FRAME_E_SHORT;
    /* the counts the bytes are copied by: the nodes and arrays the frame holds */
    BC_ASSERT(h.node_count <= f->capacity && f->array_count <= FRAME_MAX_ARRAYS);
    unsigned char *b = buf;
    uint32_t magic = FRAME_MAGIC;
    uint16_t reserved = 0;
    PUT(0, magic);
    PUT(4, h.version);
    PUT(6, h.flags);
    PUT(8, h.seq);
    PUT(16, h.step);
    PUT(24, h.time);
    PUT(32, h.node_count);
    PUT(36, h.array_count);
    PUT(38, h.array_floats);
    PUT(40, h.threshold);
    PUT(44, h.radius);
    memcpy(b + 48, h.bounds_min, 12);
    memcpy(b + 60, h.bounds_max, 12);
    PUT(72, h.strength);
    PUT(76, h.minor);
    PUT(78, reserved);
    size_t off = FRAME_HEADER_SIZE;
    memcpy(b + off, f->nodes, (size_t)h.node_count * sizeof(frame_node));
    off += (size_t)h.node_count * sizeof(frame_node);
    for (uint32_t k = 0; k < f->array_count; k++) {
        const frame_array *a = &f->arrays[k];
        unsigned char *d = b + off;
        memset(d, 0, FRAME_ARRAY_DESC_SIZE);
        memcpy(d, a->name, strnlen(a->name, FRAME_NAME_MAX - 1));
        memcpy(d + FRAME_NAME_MAX, a->unit, strnlen(a->unit, FRAME_UNIT_MAX - 1));
        uint16_t c = (uint16_t)a->components;
        memcpy(d + FRAME_NAME_MAX + FRAME_UNIT_MAX, &c, 2);
        off += FRAME_ARRAY_DESC_SIZE;
        size_t bytes = (size_t)h.node_count * a->components * 4;
        memcpy(b + off, a->data, bytes);
        off += bytes;
    }
    return (long)need;
}

int frame_decode_header(frame_header *h, const void *buf, size_t len)
{
    const unsigned char *b = buf;
    if (len < FRAME_HEADER_SIZE)
        return FRAME_E_SHORT;
    uint32_t magic;
    GET(0, magic);
    if (magic != FRAME_MAGIC)
        return FRAME_E_MAGIC;
    memset(h, 0, sizeof *h);
    GET(4, h->version);
    GET(6, h->flags);
    GET(8, h->seq);
    GET(16, h->step);
    GET(24, h->time);
    GET(32, h->node_count);
    if (h->version == 1) {
        uint32_t kind;
        GET(36, kind);
        /* v1: an attribute is one array of one float, of a known kind */
        if ((h->flags & FRAME_FLAG_V1_ATTR) &&
            (kind == FRAME_ATTR_NONE || kind > FRAME_ATTR_PRESSURE))
            return FRAME_E_PARAM;
        h->array_count = h->array_floats = (h->flags & FRAME_FLAG_V1_ATTR) ? 1 : 0;
        h->minor = (uint16_t)kind; /* carried to frame_decode; not a minor in version 1 */
    } else {
        GET(36, h->array_count);
        GET(38, h->array_floats);
        GET(76, h->minor);
    }
    GET(40, h->threshold);
    GET(44, h->radius);
    memcpy(h->bounds_min, b + 48, 12);
    memcpy(h->bounds_max, b + 60, 12);
    GET(72, h->strength);
    return frame_header_check(h);
}

/* 1 when the n bytes at p hold a string and NUL padding: a NUL, and only NULs after the
 * first (so that a decoded frame re-encodes to the same bytes). */
static int zero_padded(const unsigned char *p, size_t n)
{
    size_t len = strnlen((const char *)p, n);
    if (len == n)
        return 0;
    for (size_t i = len; i < n; i++)
        if (p[i])
            return 0;
    return 1;
}

/* Reads the descriptors in place and checks them against the header: names, units and
 * component counts allowed, no name twice, components adding up to array_floats and the
 * lengths to len. d receives the arrays' names, units and counts, data left NULL. */
static int wire_arrays(const unsigned char *b, size_t len, const frame_header *h, frame_array *d,
                       size_t *value_off)
{
    size_t off = FRAME_HEADER_SIZE + (size_t)h->node_count * sizeof(frame_node);
    uint32_t floats = 0;
    for (uint32_t k = 0; k < h->array_count; k++) {
        if (off + FRAME_ARRAY_DESC_SIZE > len)
            return FRAME_E_SHORT;
        const unsigned char *p = b + off;
        memset(&d[k], 0, sizeof d[k]);
        memcpy(d[k].name, p, FRAME_NAME_MAX);
        memcpy(d[k].unit, p + FRAME_NAME_MAX, FRAME_UNIT_MAX);
        uint16_t c, fl;
        uint32_t res;
        memcpy(&c, p + FRAME_NAME_MAX + FRAME_UNIT_MAX, 2);
        memcpy(&fl, p + FRAME_NAME_MAX + FRAME_UNIT_MAX + 2, 2);
        memcpy(&res, p + FRAME_NAME_MAX + FRAME_UNIT_MAX + 4, 4);
        if (!zero_padded((const unsigned char *)d[k].name, FRAME_NAME_MAX) ||
            !zero_padded((const unsigned char *)d[k].unit, FRAME_UNIT_MAX) ||
            !frame_array_name_ok(d[k].name) || !unit_ok(d[k].unit) || c < 1 ||
            c > FRAME_ARRAY_MAX_COMPONENTS || fl != 0 || res != 0)
            return FRAME_E_ARRAY;
        for (uint32_t j = 0; j < k; j++)
            if (!strcmp(d[j].name, d[k].name))
                return FRAME_E_ARRAY;
        d[k].components = c;
        floats += c;
        if (floats > h->array_floats)
            return FRAME_E_ARRAY;
        value_off[k] = off + FRAME_ARRAY_DESC_SIZE;
        off = value_off[k] + (size_t)h->node_count * c * 4;
    }
    if (floats != h->array_floats)
        return FRAME_E_ARRAY;
    return 0;
}

/* Checks the lengths and the values of the wire form in b (len bytes, header h already
 * checked) and, when dst is not NULL, copies it into dst. */
static int wire_body(frame *dst, const unsigned char *b, size_t len, const frame_header *h)
{
    size_t need = header_wire_size(h);
    if (len < need)
        return FRAME_E_SHORT;
    if (len > need)
        return FRAME_E_LONG;
    frame_array desc[FRAME_MAX_ARRAYS];
    size_t value_off[FRAME_MAX_ARRAYS];
    uint32_t n = h->node_count;
    if (h->version == 1) {
        if (h->array_count) {
            uint32_t kind = h->minor;
            memset(&desc[0], 0, sizeof desc[0]);
            snprintf(desc[0].name, FRAME_NAME_MAX, "%s", frame_attr_name(kind));
            snprintf(desc[0].unit, FRAME_UNIT_MAX, "%s", frame_attr_unit(kind));
            desc[0].components = 1;
            value_off[0] = FRAME_HEADER_SIZE + (size_t)n * sizeof(frame_node);
        }
    } else {
        int rc = wire_arrays(b, len, h, desc, value_off);
        if (rc)
            return rc;
    }
    if (!dst) {
        for (uint32_t i = 0; i < n; i++) {
            frame_node nd;
            memcpy(&nd, b + FRAME_HEADER_SIZE + (size_t)i * sizeof nd, sizeof nd);
            int rc = node_check(&nd);
            if (rc)
                return rc;
        }
        for (uint32_t k = 0; k < h->array_count; k++)
            for (size_t i = 0; i < (size_t)n * desc[k].components; i++) {
                float v;
                memcpy(&v, b + value_off[k] + 4 * i, 4);
                if (!isfinite(v))
                    return FRAME_E_NONFINITE;
            }
        for (uint32_t k = 0; k < h->array_count; k++)
            if (!strcmp(desc[k].name, FRAME_ARRAY_ANISO)) {
                if (desc[k].components != 6)
                    return FRAME_E_ARRAY;
                for (uint32_t i = 0; i < n; i++) {
                    float g[6];
                    memcpy(g, b + value_off[k] + 24 * (size_t)i, sizeof g);
                    if (frame_aniso_check(g, NULL, 0))
                        return FRAME_E_ANISO;
                }
            }
        return 0;
    }
    frame_reserve(dst, n);
    memcpy(dst->nodes, b + FRAME_HEADER_SIZE, (size_t)n * sizeof(frame_node));
    frame_arrays_clear(dst);
    for (uint32_t k = 0; k < h->array_count; k++) {
        float *v;
        int rc = frame_array_add(dst, desc[k].name, desc[k].unit, desc[k].components, &v);
        if (rc)
            return rc;
        memcpy(v, b + value_off[k], (size_t)n * desc[k].components * 4);
    }
    dst->hdr = *h;
    dst->hdr.version = FRAME_VERSION;
    dst->hdr.minor = h->version == 1 ? 0 : h->minor;
    dst->hdr.flags = h->array_count ? FRAME_FLAG_ARRAYS : 0;
    return frame_validate(dst, NULL);
}

int frame_wire_check(const void *buf, size_t len, frame_header *h)
{
    int rc = frame_decode_header(h, buf, len);
    if (rc)
        return rc;
    return wire_body(NULL, buf, len, h);
}

int frame_decode(frame *dst, const void *buf, size_t len)
{
    frame_header h;
    int rc = frame_decode_header(&h, buf, len);
    if (rc)
        return rc;
    /* The bytes are copied once into dst's memory and validated there (buf may change). */
    return wire_body(dst, buf, len, &h);
}

static const char *const attr_names[] = {"none", "speed", "density", "pressure"};
static const char *const attr_units[] = {"", "m/s", "kg/m^3", "Pa"};

const char *frame_attr_name(uint32_t kind)
{
    return kind <= FRAME_ATTR_PRESSURE ? attr_names[kind] : "?";
}

const char *frame_attr_unit(uint32_t kind)
{
    return kind <= FRAME_ATTR_PRESSURE ? attr_units[kind] : "";
}

int frame_attr_parse(const char *name)
{
    for (int k = 0; k <= FRAME_ATTR_PRESSURE; k++)
        if (name && !strcmp(name, attr_names[k]))
            return k;
    return -1;
}
