/* frame.h: the frame contract every blobcast process speaks.
 *
 * A frame is one instant of a node-based implicit surface: nodes with a centre and a
 * support radius, plus the iso threshold T and default radius R the renderer should use.
 * The simulator publishes frames into the ring, dumps record them, viewers draw them.
 *
 * Wire form (little-endian, the same bytes in the ring and in dumps):
 *
 *   offset size  field
 *   0      4     magic        'B','C','F','R'
 *   4      2     version      FRAME_VERSION (a reader rejects any other)
 *   6      2     flags        FRAME_FLAG_*
 *   8      8     seq          frame sequence number, from 0, per producer run
 *   16     8     step         simulation step this frame was taken at
 *   24     8     time         simulation time in seconds (double)
 *   32     4     node_count   number of nodes (<= FRAME_MAX_NODES)
 *   36     4     attr_kind    FRAME_ATTR_* : what the optional attribute holds
 *   40     4     threshold    iso threshold T (float, 0 < T)
 *   44     4     radius       default support radius R (float, > 0)
 *   48     12    bounds_min   axis-aligned bounds of the domain (3 floats)
 *   60     12    bounds_max
 *   72     4     strength     kernel strength s of every node (float, > 0; 1 by default)
 *   76     4     reserved     0
 *   80     16*n  nodes        x, y, z, support radius (4 floats each)
 *   ...    4*n   attr         one float per node, present iff FRAME_FLAG_ATTR
 *
 * Total: FRAME_HEADER_SIZE + 16 n (+ 4 n). Validation rejects a wrong magic or version,
 * counts beyond capacity or beyond the bytes present, NaN/Inf anywhere, radii <= 0,
 * thresholds <= 0 or >= strength, and bounds with min > max.
 */
#ifndef BLOBCAST_FRAME_H
#define BLOBCAST_FRAME_H

#include <stddef.h>
#include <stdint.h>

#define FRAME_MAGIC 0x52464342u /* "BCFR" read as a little-endian u32 */
#define FRAME_VERSION 1
#define FRAME_HEADER_SIZE 80
#define FRAME_MAX_NODES (1u << 22) /* 4 M nodes: 80 MiB with attribute */

enum frame_flags {
    FRAME_FLAG_ATTR = 1u << 0, /* a per-node attribute array follows the nodes */
};

enum frame_attr_kind {
    FRAME_ATTR_NONE = 0,
    FRAME_ATTR_SPEED = 1,    /* |v| in m/s */
    FRAME_ATTR_DENSITY = 2,  /* rho in kg/m^3 */
    FRAME_ATTR_PRESSURE = 3, /* p in Pa (gauge: 0 at rest density) */
};

/* The quantity an attribute kind holds ("speed", "density", "pressure"; "none") and its SI
 * unit ("m/s", "kg/m^3", "Pa"; ""), for legends. Unknown kinds give "?" and "". */
const char *frame_attr_name(uint32_t kind);
const char *frame_attr_unit(uint32_t kind);
/* The kind named name (as frame_attr_name gives it), or -1. */
int frame_attr_parse(const char *name);

/* One node: centre and support radius. 16 bytes, the GPU-friendly vec4. */
typedef struct frame_node {
    float x, y, z, r;
} frame_node;

/* The decoded header, field for field as on the wire. */
typedef struct frame_header {
    uint16_t version;
    uint16_t flags;
    uint64_t seq;
    uint64_t step;
    double time;
    uint32_t node_count;
    uint32_t attr_kind;
    float threshold;
    float radius;
    float bounds_min[3];
    float bounds_max[3];
    float strength;
} frame_header;

/* A frame in memory. It owns nodes[] and attr[] (capacity entries each); attr is used only
 * when hdr.flags has FRAME_FLAG_ATTR. */
typedef struct frame {
    frame_header hdr;
    frame_node *nodes;
    float *attr;
    uint32_t capacity;
} frame;

/* Errors: 0 or a negative code, frame_strerror() names it. */
enum frame_error {
    FRAME_OK = 0,
    FRAME_E_SHORT = -1001,     /* fewer bytes than the header or the counts need */
    FRAME_E_MAGIC = -1002,     /* not a frame */
    FRAME_E_VERSION = -1003,   /* another frame format version */
    FRAME_E_COUNT = -1004,     /* node count beyond FRAME_MAX_NODES or the capacity */
    FRAME_E_NONFINITE = -1005, /* NaN or Inf in a header field or a node */
    FRAME_E_RADIUS = -1006,    /* a radius <= 0 */
    FRAME_E_PARAM = -1007,     /* threshold, strength, bounds or flags out of range */
    FRAME_E_LONG = -1008,      /* more bytes than the counts say */
};

const char *frame_strerror(int err);

/* Creates a frame able to hold capacity nodes (<= FRAME_MAX_NODES), with defaults:
 * T = 0.5, R = 1, s = 1, no attribute, empty bounds. Never returns NULL. */
frame *frame_create(uint32_t capacity);
void frame_destroy(frame *f); /* NULL is a no-op */
/* Grows the arrays to hold at least n nodes (contents kept). */
void frame_reserve(frame *f, uint32_t n);

/* Fills bounds_min/max with the nodes' extent grown by each node's radius. */
void frame_compute_bounds(frame *f);

/* Checks every field and every node. Returns 0 or a FRAME_E_* code. When bad_node is not
 * NULL it receives the index of the first bad node (or UINT32_MAX for a header field). */
int frame_validate(const frame *f, uint32_t *bad_node);

/* Bytes of the wire form of a frame with n nodes. */
size_t frame_wire_size(uint32_t n, int has_attr);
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

#endif
