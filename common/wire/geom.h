/* geom.h: the producer's static scene geometry (tank, obstacle boxes and spheres), as it
 * travels beside the frames: once per producer run in the ring's header page
 * (ring_writer_set_scene) and once per dump in a scene record (dump_writer_set_scene).
 *
 * Wire form (little-endian):
 *
 *   offset size  field
 *   0      4     magic        'B','C','G','M'
 *   4      2     version      GEOM_VERSION (a reader rejects any other)
 *   6      2     flags        GEOM_FLAG_* (unknown bits are rejected)
 *   8      4     count        number of shapes (<= GEOM_MAX_SHAPES)
 *   12     4     reserved     0
 *   16     24    tank         min[3], max[3] (meaningful iff GEOM_FLAG_TANK)
 *   40     28*n  shapes       u32 kind, then 6 floats: a box's min[3], max[3]; a sphere's
 *                             centre[3], radius, 0, 0
 *
 * Validation rejects a wrong magic or version, a length other than 40 + 28 n, unknown
 * flags or kinds, NaN/Inf, boxes with min > max, radii <= 0 and non-zero padding. Anything
 * read from a ring or a file goes through geom_decode, which copies before it checks.
 */
#ifndef BLOBCAST_GEOM_H
#define BLOBCAST_GEOM_H

#include "bc_error.h"

#include <stddef.h>
#include <stdint.h>

#define GEOM_MAGIC 0x4d474342u /* "BCGM" read as a little-endian u32 */
#define GEOM_VERSION 1
#define GEOM_HEADER_SIZE 40
#define GEOM_SHAPE_SIZE 28
#define GEOM_MAX_SHAPES 64
#define GEOM_WIRE_MAX (GEOM_HEADER_SIZE + GEOM_MAX_SHAPES * GEOM_SHAPE_SIZE) /* 1832 */

enum geom_flags {
    GEOM_FLAG_TANK = 1u << 0, /* the tank box is present */
};

typedef enum geom_kind {
    GEOM_BOX = 0,
    GEOM_SPHERE = 1,
} geom_kind;

typedef struct geom_shape {
    geom_kind kind;
    float a[3]; /* box: min; sphere: centre */
    float b[3]; /* box: max; sphere: radius in b[0], b[1] = b[2] = 0 */
} geom_shape;

typedef struct geom_stage {
    uint32_t flags;
    float tank_min[3], tank_max[3];
    uint32_t count;
    geom_shape shapes[GEOM_MAX_SHAPES];
} geom_stage;

/* The scene record's error table X(name, value, message), in its range (bc_error.h):
 * GEOM_E_SHORT fewer or more bytes than the count needs; GEOM_E_COUNT more than
 * GEOM_MAX_SHAPES; GEOM_E_VALUE a non-finite value, an inverted box, a radius <= 0, bad
 * padding; GEOM_E_KIND unknown flags or shape kind. Any other negative code is -errno. */
#define GEOM_ERRORS(X)                                                                             \
    X(GEOM_OK, 0, "ok")                                                                            \
    X(GEOM_E_SHORT, -4001, "scene record length does not match its shape count")                   \
    X(GEOM_E_MAGIC, -4002, "not a scene record (bad magic)")                                       \
    X(GEOM_E_VERSION, -4003, "unsupported scene record version")                                   \
    X(GEOM_E_COUNT, -4004, "too many shapes in the scene record")                                  \
    X(GEOM_E_VALUE, -4005, "scene record holds a bad value (NaN, inverted box, radius <= 0)")      \
    X(GEOM_E_KIND, -4006, "scene record has unknown flags or shape kind")

enum geom_error { GEOM_ERRORS(BC_ERROR_ENUM) };

const char *geom_strerror(int err);

/* An empty scene: no tank, no shapes. */
void geom_stage_init(geom_stage *g);
/* Appends a box or a sphere; -ENOSPC when full. */
int geom_add_box(geom_stage *g, const float min[3], const float max[3]);
int geom_add_sphere(geom_stage *g, const float centre[3], float radius);
void geom_set_tank(geom_stage *g, const float min[3], const float max[3]);

/* Checks every field. 0 or a GEOM_E_* code. */
int geom_validate(const geom_stage *g);
size_t geom_wire_size(uint32_t count);
/* Writes the wire form into buf (cap bytes): the length, or GEOM_E_SHORT. Validates first
 * (a GEOM_E_* code for a bad scene). */
long geom_encode(const geom_stage *g, void *buf, size_t cap);
/* Parses len bytes (read once each, so buf may be someone else's memory) and validates the
 * result. 0 or a GEOM_E_* code; dst is untouched on failure. */
int geom_decode(geom_stage *dst, const void *buf, size_t len);

#endif
