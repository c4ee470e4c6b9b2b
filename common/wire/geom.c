/* geom.c: the scene geometry record (format in geom.h).
 *
 * The record is small (at most 1832 bytes) and written once per producer run, so the codec
 * favours plain checks over speed: decode copies the bytes into a local scene, validates
 * the copy and only then hands it out, so a torn or hostile record can fail but never
 * yields a half-checked scene. Integers and floats are stored in host order, like frames
 * (frame.h): every supported host is little-endian.
 */
#include "geom.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#define GEOM_ERROR_CHECK(name, value, msg) BC_ERROR_CHECK(BC_ERR_GEOM, name, value)
GEOM_ERRORS(GEOM_ERROR_CHECK)

const char *geom_strerror(int err)
{
    switch (err) {
        GEOM_ERRORS(BC_ERROR_CASE)
    default:
        return err < 0 ? strerror(-err) : "unknown scene record error";
    }
}

void geom_stage_init(geom_stage *g)
{
    memset(g, 0, sizeof *g);
}

static int geom_push(geom_stage *g, geom_kind kind, const float a[3], const float b[3])
{
    if (g->count >= GEOM_MAX_SHAPES)
        return -ENOSPC;
    geom_shape *s = &g->shapes[g->count++];
    s->kind = kind;
    memcpy(s->a, a, sizeof s->a);
    memcpy(s->b, b, sizeof s->b);
    return 0;
}

int geom_add_box(geom_stage *g, const float min[3], const float max[3])
{
    return geom_push(g, GEOM_BOX, min, max);
}

int geom_add_sphere(geom_stage *g, const float centre[3], float radius)
{
    const float b[3] = {radius, 0.0f, 0.0f};
    return geom_push(g, GEOM_SPHERE, centre, b);
}

void geom_set_tank(geom_stage *g, const float min[3], const float max[3])
{
    g->flags |= GEOM_FLAG_TANK;
    memcpy(g->tank_min, min, sizeof g->tank_min);
    memcpy(g->tank_max, max, sizeof g->tank_max);
}

static int box_ok(const float lo[3], const float hi[3])
{
    for (int k = 0; k < 3; k++)
        if (!isfinite(lo[k]) || !isfinite(hi[k]) || lo[k] > hi[k])
            return 0;
    return 1;
}

int geom_validate(const geom_stage *g)
{
    if (g->flags & ~(uint32_t)GEOM_FLAG_TANK)
        return GEOM_E_KIND;
    if (g->count > GEOM_MAX_SHAPES)
        return GEOM_E_COUNT;
    if ((g->flags & GEOM_FLAG_TANK) && !box_ok(g->tank_min, g->tank_max))
        return GEOM_E_VALUE;
    for (uint32_t i = 0; i < g->count; i++) {
        const geom_shape *s = &g->shapes[i];
        if (s->kind == GEOM_BOX) {
            if (!box_ok(s->a, s->b))
                return GEOM_E_VALUE;
        } else if (s->kind == GEOM_SPHERE) {
            for (int k = 0; k < 3; k++)
                if (!isfinite(s->a[k]))
                    return GEOM_E_VALUE;
            if (!isfinite(s->b[0]) || !(s->b[0] > 0.0f) || s->b[1] != 0.0f || s->b[2] != 0.0f)
                return GEOM_E_VALUE;
        } else {
            return GEOM_E_KIND;
        }
    }
    return 0;
}

size_t geom_wire_size(uint32_t count)
{
    return GEOM_HEADER_SIZE + (size_t)count * GEOM_SHAPE_SIZE;
}

long geom_encode(const geom_stage *g, void *buf, size_t cap)
{
    int rc = geom_validate(g);
    if (rc)
        return rc;
    size_t need = geom_wire_size(g->count);
    if (cap < need)
        return GEOM_E_SHORT;
    unsigned char *b = buf;
    uint32_t magic = GEOM_MAGIC, count = g->count, reserved = 0;
    uint16_t version = GEOM_VERSION, flags = (uint16_t)g->flags;
    memcpy(b + 0, &magic, 4);
    memcpy(b + 4, &version, 2);
    memcpy(b + 6, &flags, 2);
    memcpy(b + 8, &count, 4);
    memcpy(b + 12, &reserved, 4);
    memcpy(b + 16, g->tank_min, 12);
    memcpy(b + 28, g->tank_max, 12);
    for (uint32_t i = 0; i < g->count; i++) {
        unsigned char *s = b + GEOM_HEADER_SIZE + (size_t)i * GEOM_SHAPE_SIZE;
        uint32_t kind = (uint32_t)g->shapes[i].kind;
        memcpy(s, &kind, 4);
        memcpy(s + 4, g->shapes[i].a, 12);
        memcpy(s + 16, g->shapes[i].b, 12);
    }
    return (long)need;
}

int geom_decode(geom_stage *dst, const void *buf, size_t len)
{
    if (len < GEOM_HEADER_SIZE)
        return GEOM_E_SHORT;
    /* one copy, then every check on the copy: buf may change under us */
    unsigned char b[GEOM_WIRE_MAX];
    size_t n = len < sizeof b ? len : sizeof b;
    memcpy(b, buf, n);
    uint32_t magic, count, reserved;
    uint16_t version, flags;
    memcpy(&magic, b + 0, 4);
    memcpy(&version, b + 4, 2);
    memcpy(&flags, b + 6, 2);
    memcpy(&count, b + 8, 4);
    memcpy(&reserved, b + 12, 4);
    if (magic != GEOM_MAGIC)
        return GEOM_E_MAGIC;
    if (version != GEOM_VERSION)
        return GEOM_E_VERSION;
    if (count > GEOM_MAX_SHAPES)
        return GEOM_E_COUNT;
    if (len != geom_wire_size(count))
        return GEOM_E_SHORT;
    if (reserved != 0)
        return GEOM_E_VALUE;
    geom_stage g;
    geom_stage_init(&g);
    g.flags = flags;
    g.count = count;
    memcpy(g.tank_min, b + 16, 12);
    memcpy(g.tank_max, b + 28, 12);
    for (uint32_t i = 0; i < count; i++) {
        const unsigned char *s = b + GEOM_HEADER_SIZE + (size_t)i * GEOM_SHAPE_SIZE;
        uint32_t kind;
        memcpy(&kind, s, 4);
        if (kind > GEOM_SPHERE)
            return GEOM_E_KIND;
        g.shapes[i].kind = (geom_kind)kind;
        memcpy(g.shapes[i].a, s + 4, 12);
        memcpy(g.shapes[i].b, s + 16, 12);
    }
    int rc = geom_validate(&g);
    if (rc)
        return rc;
    *dst = g;
    return 0;
}
