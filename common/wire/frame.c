/* frame.c: encode, decode and validate frames (the contract is in frame.h).
 *
 * The wire form is defined little-endian; every host blobcast targets is little-endian, so
 * fields are copied with memcpy and the byte-order probe lives in the ring header. decode
 * reads each byte of the input once, into the caller's memory, and validates the copy:
 * the input may be shared memory another process is writing. */
#include "frame.h"

#include "xalloc.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *frame_strerror(int err)
{
    switch (err) {
    case FRAME_OK:
        return "ok";
    case FRAME_E_SHORT:
        return "frame truncated: fewer bytes than its counts need";
    case FRAME_E_MAGIC:
        return "not a blobcast frame (bad magic)";
    case FRAME_E_VERSION:
        return "unsupported frame format version";
    case FRAME_E_COUNT:
        return "node count beyond capacity";
    case FRAME_E_NONFINITE:
        return "NaN or Inf in frame";
    case FRAME_E_RADIUS:
        return "node radius not positive";
    case FRAME_E_PARAM:
        return "frame parameter out of range (threshold, strength, bounds or flags)";
    case FRAME_E_LONG:
        return "frame has trailing bytes beyond its counts";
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
    f->hdr.threshold = 0.5f;
    f->hdr.radius = 1.0f;
    f->hdr.strength = 1.0f;
    f->capacity = capacity;
    f->nodes = xmalloc_array(capacity ? capacity : 1, sizeof *f->nodes);
    f->attr = xmalloc_array(capacity ? capacity : 1, sizeof *f->attr);
    return f;
}

void frame_destroy(frame *f)
{
    if (!f)
        return;
    free(f->nodes);
    free(f->attr);
    free(f);
}

void frame_reserve(frame *f, uint32_t n)
{
    if (n <= f->capacity)
        return;
    uint32_t cap = xgrow_capacity(f->capacity, n, 16);
    f->nodes = xrealloc_array(f->nodes, cap, sizeof *f->nodes);
    f->attr = xrealloc_array(f->attr, cap, sizeof *f->attr);
    f->capacity = cap;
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

static int frame_header_check(const frame_header *h)
{
    if (h->version != FRAME_VERSION)
        return FRAME_E_VERSION;
    if (h->flags & ~(uint16_t)FRAME_FLAG_ATTR)
        return FRAME_E_PARAM;
    if (h->node_count > FRAME_MAX_NODES)
        return FRAME_E_COUNT;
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
    if (h->attr_kind > FRAME_ATTR_PRESSURE)
        return FRAME_E_PARAM;
    for (int a = 0; a < 3; a++)
        if (h->bounds_min[a] > h->bounds_max[a])
            return FRAME_E_PARAM;
    return FRAME_OK;
}

int frame_validate(const frame *f, uint32_t *bad_node)
{
    if (bad_node)
        *bad_node = UINT32_MAX;
    int rc = frame_header_check(&f->hdr);
    if (rc)
        return rc;
    if (f->hdr.node_count > f->capacity)
        return FRAME_E_COUNT;
    int has_attr = (f->hdr.flags & FRAME_FLAG_ATTR) != 0;
    for (uint32_t i = 0; i < f->hdr.node_count; i++) {
        const frame_node *n = &f->nodes[i];
        int bad = 0;
        if (!isfinite(n->x) || !isfinite(n->y) || !isfinite(n->z) || !isfinite(n->r) ||
            (has_attr && !isfinite(f->attr[i])))
            bad = FRAME_E_NONFINITE;
        else if (!(n->r > 0.0f))
            bad = FRAME_E_RADIUS;
        if (bad) {
            if (bad_node)
                *bad_node = i;
            return bad;
        }
    }
    return FRAME_OK;
}

size_t frame_wire_size(uint32_t n, int has_attr)
{
    return FRAME_HEADER_SIZE + (size_t)n * sizeof(frame_node) + (has_attr ? (size_t)n * 4 : 0);
}

#define PUT(off, v) memcpy(b + (off), &(v), sizeof(v))
#define GET(off, v) memcpy(&(v), b + (off), sizeof(v))

long frame_encode(const frame *f, void *buf, size_t cap)
{
    const frame_header *h = &f->hdr;
    int has_attr = (h->flags & FRAME_FLAG_ATTR) != 0;
    size_t need = frame_wire_size(h->node_count, has_attr);
    if (cap < need)
        return FRAME_E_SHORT;
    unsigned char *b = buf;
    uint32_t magic = FRAME_MAGIC, reserved = 0;
    PUT(0, magic);
    PUT(4, h->version);
    PUT(6, h->flags);
    PUT(8, h->seq);
    PUT(16, h->step);
    PUT(24, h->time);
    PUT(32, h->node_count);
    PUT(36, h->attr_kind);
    PUT(40, h->threshold);
    PUT(44, h->radius);
    memcpy(b + 48, h->bounds_min, 12);
    memcpy(b + 60, h->bounds_max, 12);
    PUT(72, h->strength);
    PUT(76, reserved);
    memcpy(b + FRAME_HEADER_SIZE, f->nodes, (size_t)h->node_count * sizeof(frame_node));
    if (has_attr)
        memcpy(b + FRAME_HEADER_SIZE + (size_t)h->node_count * sizeof(frame_node), f->attr,
               (size_t)h->node_count * 4);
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
    GET(4, h->version);
    GET(6, h->flags);
    GET(8, h->seq);
    GET(16, h->step);
    GET(24, h->time);
    GET(32, h->node_count);
    GET(36, h->attr_kind);
    GET(40, h->threshold);
    GET(44, h->radius);
    memcpy(h->bounds_min, b + 48, 12);
    memcpy(h->bounds_max, b + 60, 12);
    GET(72, h->strength);
    return frame_header_check(h);
}

int frame_decode(frame *dst, const void *buf, size_t len)
{
    frame_header h;
    int rc = frame_decode_header(&h, buf, len);
    if (rc)
        return rc;
    int has_attr = (h.flags & FRAME_FLAG_ATTR) != 0;
    size_t need = frame_wire_size(h.node_count, has_attr);
    if (len < need)
        return FRAME_E_SHORT;
    if (len > need)
        return FRAME_E_LONG;
    frame_reserve(dst, h.node_count);
    const unsigned char *b = buf;
    memcpy(dst->nodes, b + FRAME_HEADER_SIZE, (size_t)h.node_count * sizeof(frame_node));
    if (has_attr)
        memcpy(dst->attr, b + FRAME_HEADER_SIZE + (size_t)h.node_count * sizeof(frame_node),
               (size_t)h.node_count * 4);
    dst->hdr = h;
    return frame_validate(dst, NULL);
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
