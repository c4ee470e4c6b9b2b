/* frame.h: the frame contract every blobcast process speaks.
 *
 * A frame is one instant of a node-based implicit surface: nodes with a centre and a
 * support radius, plus the iso threshold T and default radius R the renderer should use,
 * and any number of named per-node arrays (velocity, density, pressure, the anisotropic
 * kernel's matrix, whatever an imported file brings), like VTK's point data. The simulator
 * publishes frames into the ring, dumps record them, viewers draw them.
 *
 * Wire form, version 2 (little-endian, the same bytes in the ring and in dumps):
 *
 *   offset size  field
 *   0      4     magic        'B','C','F','R'
 *   4      2     version      FRAME_VERSION, the major version (2; readers also take 1)
 *   6      2     flags        FRAME_FLAG_* (0 or FRAME_FLAG_ARRAYS)
 *   8      8     seq          frame sequence number, from 0, per producer run
 *   16     8     step         simulation step this frame was taken at
 *   24     8     time         simulation time in seconds (double)
 *   32     4     node_count   number of nodes (<= FRAME_MAX_NODES)
 *   36     2     array_count  number of per-node arrays (<= FRAME_MAX_ARRAYS)
 *   38     2     array_floats floats per node over all arrays (<= FRAME_MAX_ARRAY_FLOATS)
 *   40     4     threshold    iso threshold T (float, 0 < T)
 *   44     4     radius       default support radius R (float, > 0)
 *   48     12    bounds_min   the domain (the simulator's tank; empty when unknown)
 *   60     12    bounds_max
 *   72     4     strength     kernel strength s of every node (float, > 0; 1 by default)
 *   76     2     minor        FRAME_MINOR: additions a reader of the same major may ignore
 *   78     2     reserved     0
 *   80     16*n  nodes        x, y, z, support radius (4 floats each)
 *   then, array_count times:
 *          48    descriptor   name (24 bytes, NUL-padded), unit (16 bytes, NUL-padded),
 *                             u16 components (1..FRAME_ARRAY_MAX_COMPONENTS), u16 0, u32 0
 *          4*n*c values       node-major: node i's c components are contiguous
 *
 * Total: frame_wire_size(n, array_count, array_floats) = 80 + 16 n + 48 array_count
 * + 4 n array_floats, computable from the header alone (dumps and rings check lengths with
 * it before reading a node).
 *
 * Version 1 (read, never written): offset 36 held a u32 attr_kind, flag bit 0 said one
 * float per node followed the nodes; such a frame decodes to an array named after its kind
 * ("speed", "density" or "pressure"). A reader of version 1 refuses version 2 frames with
 * its one-line "unsupported frame format version"; within version 2, a new minor may add
 * arrays (they are all carried by name) or descriptor flags, never move a field.
 *
 * Why a node radius and a header radius: the header's R is the frame's default (what node
 * files without a radius column and the legend's scale use); every node carries its own
 * support radius, which is what the renderers draw. A producer with one R writes it in both.
 *
 * Validation rejects a wrong magic or version, counts beyond capacity or beyond the bytes
 * present, NaN/Inf anywhere (arrays included), radii <= 0, thresholds <= 0 or >= strength,
 * bounds with min > max, array names outside [A-Za-z0-9_.:-] or repeated, component
 * counts out of range, and "aniso" matrices that are not symmetric positive definite with
 * condition number <= FRAME_ANISO_MAX_COND (or an "aniso" array of other than 6 components).
 */
#ifndef BLOBCAST_FRAME_H
#define BLOBCAST_FRAME_H

#include "bc_error.h"

#include <stddef.h>
#include <stdint.h>

#define FRAME_MAGIC 0x52464342u /* "BCFR" read as a little-endian u32 */
#define FRAME_VERSION 2
#define FRAME_MINOR 0
#define FRAME_HEADER_SIZE 80
#define FRAME_MAX_NODES (1u << 22) /* 4 M nodes */
#define FRAME_MAX_ARRAYS 16
#define FRAME_MAX_ARRAY_FLOATS 24    /* per node, over all arrays */
#define FRAME_ARRAY_MAX_COMPONENTS 9 /* up to a full 3x3 tensor */
#define FRAME_ARRAY_DESC_SIZE 48
#define FRAME_NAME_MAX 24 /* array name, with its NUL */
#define FRAME_UNIT_MAX 16 /* array unit, with its NUL */

enum frame_flags {
    FRAME_FLAG_V1_ATTR = 1u << 0, /* version 1 only: one attribute float per node follows */
    FRAME_FLAG_ARRAYS = 1u << 1,  /* version 2: array_count > 0 arrays follow the nodes */
};

/* The arrays every blobcast program knows by name (any other name is carried as it is). */
#define FRAME_ARRAY_VELOCITY "velocity" /* 3 components, m/s */
#define FRAME_ARRAY_DENSITY "density"   /* 1, kg/m^3 */
#define FRAME_ARRAY_PRESSURE "pressure" /* 1, Pa (gauge: 0 at rest density) */
/* The anisotropic kernel's matrix G, 6 components (symmetric: xx, xy, xz, yy, yz, zz), 1/m:
 * node i's kernel argument is |G_i (x - c_i)|, its support {|G_i (x - c_i)| < 1}; an
 * isotropic node of radius R has G = I / R. */
#define FRAME_ARRAY_ANISO "aniso"
/* The largest condition number (longest / shortest axis) of an "aniso" matrix: a frame whose
 * "aniso" array has other than 6 components, or a matrix that is not positive definite or
 * has kappa(G) beyond this, fails validation with FRAME_E_ANISO and the node. 16 is twice
 * the kernels' default axis ratio (common/aniso/aniso.h's k_r = 8) and four times Yu & Turk's
 * k_r = 4: room for other producers' estimates, and small enough that no kernel is a needle
 * the ray caster's bounds would have to treat as a special case. */
#define FRAME_ANISO_MAX_COND 16.0f

/* Version 1's attribute kinds, kept for reading version 1 frames and files that name one
 * (an export's "attr_kind K" comment). */
enum frame_attr_kind {
    FRAME_ATTR_NONE = 0,
    FRAME_ATTR_SPEED = 1,    /* |v| in m/s */
    FRAME_ATTR_DENSITY = 2,  /* rho in kg/m^3 */
    FRAME_ATTR_PRESSURE = 3, /* p in Pa (gauge: 0 at rest density) */
};

/* The quantity a version 1 attribute kind holds ("speed", "density", "pressure"; "none") and its SI
 * unit ("m/s", "kg/m^3", "Pa"; ""), for legends. Unknown kinds give "?" and "". */
const char *frame_attr_name(uint32_t kind);
const char *frame_attr_unit(uint32_t kind);
/* The kind named name (as frame_attr_name gives it), or -1. */
int frame_attr_parse(const char *name);

/* One node: centre and support radius. 16 bytes, the GPU-friendly vec4. */
typedef struct frame_node {
    float x, y, z, r;
} frame_node;

/* The decoded header, field for field as on the wire. array_count and array_floats are
 * what frame_decode_header read (or frame_encode wrote); in a struct frame its arrays[]
 * are what counts, and encode derives both fields from them. */
typedef struct frame_header {
    uint16_t version;
    uint16_t flags;
    uint64_t seq;
    uint64_t step;
    double time;
    uint32_t node_count;
    uint16_t array_count;
    uint16_t array_floats;
    uint16_t minor;
    float threshold;
    float radius;
    float bounds_min[3];
    float bounds_max[3];
    float strength;
} frame_header;

/* One named per-node array: components floats per node, node-major. */
typedef struct frame_array {
    char name[FRAME_NAME_MAX];
    char unit[FRAME_UNIT_MAX];
    uint32_t components;
    float *data; /* owned: components x the frame's capacity floats */
} frame_array;

/* A frame in memory. It owns nodes[] (capacity entries) and each array's data. */
typedef struct frame {
    frame_header hdr;
    frame_node *nodes;
    frame_array arrays[FRAME_MAX_ARRAYS];
    uint32_t array_count;
    uint32_t capacity;
} frame;

/* Errors: 0 or a negative code, frame_strerror() names it. The table X(name, value, message)
 * makes the enum and the messages; the codes lie in the frame's range (common/base/bc_error.h). */
#define FRAME_ERRORS(X)                                                                            \
    X(FRAME_OK, 0, "ok")                                                                           \
    X(FRAME_E_SHORT, -1001, "frame truncated: fewer bytes than its counts need")                   \
    X(FRAME_E_MAGIC, -1002, "not a blobcast frame (bad magic)")                                    \
    X(FRAME_E_VERSION, -1003, "unsupported frame format version")                                  \
    X(FRAME_E_COUNT, -1004, "node count beyond capacity")                                          \
    X(FRAME_E_NONFINITE, -1005, "NaN or Inf in frame")                                             \
    X(FRAME_E_RADIUS, -1006, "node radius not positive")                                           \
    X(FRAME_E_PARAM, -1007, "frame parameter out of range (threshold, strength, bounds or flags)") \
    X(FRAME_E_LONG, -1008, "frame has trailing bytes beyond its counts")                           \
    X(FRAME_E_ARRAY, -1009, "bad per-node array (name, unit, component count, or too many)")       \
    X(FRAME_E_ANISO, -1010,                                                                        \
      "bad anisotropic kernel matrix (\"aniso\": not positive definite, or condition number "      \
      "beyond 16)")

enum frame_error { FRAME_ERRORS(BC_ERROR_ENUM) };

const char *frame_strerror(int err);

/* Creates a frame able to hold capacity nodes (<= FRAME_MAX_NODES), with defaults:
 * T = 0.5, R = 1, s = 1, no arrays, empty bounds. Never returns NULL. */
frame *frame_create(uint32_t capacity);
void frame_destroy(frame *f); /* NULL is a no-op */
/* Grows the nodes and every array to hold at least n nodes (contents kept). */
void frame_reserve(frame *f, uint32_t n);
/* Makes dst a copy of src's header, nodes and arrays (dst grows as needed). */
void frame_copy(frame *dst, const frame *src);

/* ---- per-node arrays ----
 * Adds the array name (or, when one of that name exists, keeps it, with its values when the
 * component count is the same) and sets *data to its values (components x capacity floats,
 * valid until the next frame_reserve, frame_array_* change or frame_destroy). Returns 0, or
 * FRAME_E_ARRAY for a name outside [A-Za-z0-9_.:-]{1,23}, a unit longer than 15 bytes,
 * components outside 1..FRAME_ARRAY_MAX_COMPONENTS, or one array too many (count or floats). */
int frame_array_add(frame *f, const char *name, const char *unit, uint32_t components,
                    float **data);
/* The array named name, or NULL. The pointer is valid like frame_array_add's data. */
const frame_array *frame_array_find(const frame *f, const char *name);
/* Removes the array named name (no-op when absent), or every array. */
void frame_array_remove(frame *f, const char *name);
void frame_arrays_clear(frame *f);
/* 1 when name may name an array ([A-Za-z0-9_.:-], 1..23 bytes). */
int frame_array_name_ok(const char *name);

/* A scalar quantity per node, for colouring and legends: a one-component array by its name,
 * the magnitude of a vector array by its name ("velocity"), "speed" for |velocity| when no
 * array is called speed, or one component as NAME[k] ("velocity[2]"). Writes node_count
 * values into out (when not NULL) and the unit into unit (FRAME_UNIT_MAX bytes, when not
 * NULL). Returns 0, or -ENOENT when the frame has no such quantity. */
int frame_quantity(const frame *f, const char *name, float *out, char *unit);
/* The quantities a viewer may colour by, in a stable order: "speed" first when the frame
 * has velocity, then each array (vectors by magnitude; the kernel matrix "aniso" left out).
 * Writes at most max names; returns how many there are. */
int frame_quantity_list(const frame *f, char (*names)[FRAME_NAME_MAX], int max);

/* Checks one "aniso" matrix (6 floats: xx xy xz yy yz zz): returns 0 when it is finite,
 * positive definite and kappa(G) <= FRAME_ANISO_MAX_COND, else FRAME_E_ANISO with what is
 * wrong in why (whylen bytes, when why is not NULL), e.g. "not positive definite (eigenvalues
 * -0.5, 50, 50 1/m)" or "condition number 40 > 16". */
int frame_aniso_check(const float g[6], char *why, size_t whylen);

/* Fills bounds_min/max with the nodes' extent grown by each node's radius. */
void frame_compute_bounds(frame *f);

/* Checks every field and every node. Returns 0 or a FRAME_E_* code. When bad_node is not
 * NULL it receives the index of the first bad node (or UINT32_MAX for a header field). */
int frame_validate(const frame *f, uint32_t *bad_node);

/* Bytes of the wire form of a frame with n nodes and arrays arrays of floats components per
 * node in all; frame_encoded_size for a frame as it stands; frame_wire_max the largest frame
 * there can be (FRAME_MAX_NODES, every array), the bound for a length read from a file. */
size_t frame_wire_size(uint32_t n, uint32_t arrays, uint32_t floats);
size_t frame_encoded_size(const frame *f);
size_t frame_wire_max(void);
/* Writes the wire form into buf (cap bytes). Returns the length, or FRAME_E_SHORT when cap is
 * too small. Does not validate. */
long frame_encode(const frame *f, void *buf, size_t cap);
/* Parses and validates len bytes of wire form into dst, growing dst as needed (up to
 * FRAME_MAX_NODES). The bytes are read once each, so buf may be memory someone else
 * writes: a torn read fails validation or yields a frame with valid values, never a crash.
 * Returns 0 or a FRAME_E_* code. */
int frame_decode(frame *dst, const void *buf, size_t len);
/* Only the header: for peeking at the counts. Validates the header fields. */
int frame_decode_header(frame_header *h, const void *buf, size_t len);
/* Checks len bytes of wire form in place, as frame_decode would after copying, without
 * keeping anything but the header (into h). Only for bytes the caller owns (a dump writer
 * checking what it is given): shared memory must go through frame_decode. */
int frame_wire_check(const void *buf, size_t len, frame_header *h);

#endif
