/* nodefile.h: particle files other programs write, read into one plain node table.
 *
 * Formats (docs/formats.md has the columns and fields of each):
 *   CSV   a header row naming its columns in any order (x, y, z required; radius, strength,
 *         attr, frame, time optional; other columns ignored, an empty name is pandas' index),
 *         or the older headerless "x,y,z[,radius[,strength]]" with an optional
 *         "# threshold=T radius=R strength=S field=F" comment. ',' ';' or blanks separate.
 *   PLY   ASCII, binary little- or big-endian; the vertex element's x y z [radius strength
 *         attr] properties, any scalar types; blobcast's "comment threshold ..." lines.
 *   VTK   legacy polydata or unstructured grid, ASCII or binary (big-endian), POINTS float or
 *         double, POINT_DATA arrays named radius / strength / attr (SCALARS or FIELD).
 *   XYZ   "x y z" per line (further columns ignored), or the chemists' form: a count line,
 *         a comment line, then "name x y z" lines, frame after frame.
 * A file with several frames (a CSV frame column, a multi-frame XYZ) yields the frame that
 * nf_opts.frame names, or its first.
 *
 * Every number is checked after conversion to the float it is stored in: finite, a
 * coordinate or radius no larger than NF_VALUE_MAX in magnitude, a radius or strength
 * > 0 and a radius no smaller than NF_RADIUS_MIN (so R^2 stays a normal float). A failure
 * is -EINVAL with "FILE:LINE: what" (or "FILE: node N: what" in binary data) in err.
 * These functions do not print. */
#ifndef BLOBCAST_NODEFILE_H
#define BLOBCAST_NODEFILE_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#define NF_VALUE_MAX 1e18   /* |x|, |y|, |z|, R, s: differences and squares stay finite */
#define NF_RADIUS_MIN 1e-18 /* R^2 stays a normal float */

typedef enum nf_format {
    NF_FORMAT_AUTO = 0, /* by content ("ply", "# vtk"), then by extension (.xyz), else CSV */
    NF_FORMAT_CSV,
    NF_FORMAT_PLY,
    NF_FORMAT_VTK,
    NF_FORMAT_XYZ,
} nf_format;

const char *nf_format_name(nf_format f);

typedef struct nf_opts {
    nf_format format;
    int64_t frame;      /* the frame to load (CSV frame value, XYZ block); -1: the first */
    uint32_t max_nodes; /* 0: FRAME_MAX_NODES (per frame) */
    int all_frames;     /* a CSV frame column: load the rows of every frame in one pass, each
                         * node's frame value in nf_data.row_frame; nf_each_frame splits them */
    const volatile sig_atomic_t *stop; /* non-zero stops the parse (-ECANCELED) within
                                        * 65536 lines or vertices (CSV, XYZ, PLY) */
} nf_opts;

nf_opts nf_opts_default(void);

/* One frame of a file. p holds 3 floats per node; r and s hold -1 where the file gave no
 * value for that node (the caller applies its defaults); attr 0 where none. */
typedef struct nf_data {
    uint32_t count, cap;
    float *p, *r, *s, *attr;
    int has_radius, has_strength, has_attr; /* a column/property/array was present */
    /* From the file's own header or comments; <= 0 (field -1) when not given. */
    double threshold, radius, strength;
    int field; /* 0 bounded, 1 classic, -1 not given */
    double time;
    int has_time;
    float domain[6]; /* "domain x0,y0,z0,x1,y1,z1" in a comment or title: the tank */
    int has_domain;
    int attr_kind; /* "attr_kind K" in a comment or title (frame.h's FRAME_ATTR_*), else 0 */
    int64_t frame; /* the frame loaded (its frame value), -1 for single-frame files */
    int64_t frame_lo, frame_hi; /* range of frame values seen (multi-frame files) */
    uint64_t frames;            /* frames in the file (1 for single-frame formats) */
    nf_format format;
    int64_t *row_frame; /* nf_opts.all_frames with a frame column: each node's frame value */
    double *row_time;   /* ... and its time (NaN where the row gave none); else both NULL */
} nf_data;

void nf_data_init(nf_data *d);
void nf_data_free(nf_data *d); /* frees the arrays, leaves d empty and reusable */

/* Reads path. Returns 0, -EINVAL (bad content, message in err), -ECANCELED (nf_opts.stop),
 * or -errno (open/read). */
int nf_load(nf_data *d, const char *path, const nf_opts *o, char *err, size_t errlen);
/* The same from memory: buf[0..len) is the file's content, name is used in messages. */
int nf_parse(nf_data *d, const char *name, const void *buf, size_t len, const nf_opts *o, char *err,
             size_t errlen);

/* The frames of d (loaded with nf_opts.all_frames) in order of their frame value, rows of
 * a frame in file order, each handed to fn as its own nf_data (frame, time and the
 * has_radius/has_strength of its rows; the file's header values). A d without row_frame is
 * one frame, handed as it is. Linear after one sort, whatever the gaps between frame values.
 * Returns 0, fn's first non-zero return, or -EINVAL with "NAME: frame K: more than N nodes"
 * in err when a frame holds more than max_nodes (0: FRAME_MAX_NODES). */
int nf_each_frame(const nf_data *d, const char *name, uint32_t max_nodes,
                  int (*fn)(void *ctx, const nf_data *frame), void *ctx, char *err, size_t errlen);

/* "x0,y0,z0,x1,y1,z1" (a domain box, min <= max on every axis, coordinates as nodefile.h
 * checks them) into b. 0 or -1. */
int nf_parse_domain(const char *s, float b[6]);

/* File-sequence names ("part_%04d.vtk"): 1 when name holds exactly one integer conversion
 * (%d, %u or %i with an optional zero flag and width) and no other '%' than "%%", 0 when it
 * holds none, -1 when it is malformed. */
int nf_name_pattern(const char *name);
/* Expands a pattern (nf_name_pattern() == 1) with k into buf; "%%" becomes '%'. Returns 0,
 * or -1 when buf is too small. */
int nf_name_expand(const char *pattern, uint64_t k, char *buf, size_t cap);

/* Median over the nodes of the distance to the nearest other node (exact, through a
 * uniform grid); 0 when fewer than two nodes or all coincide. */
double nf_median_spacing(const float *p, uint32_t n);
/* The same, giving up (-1) once *stop is non-zero (looked at every 4096 nodes). */
double nf_median_spacing_stop(const float *p, uint32_t n, const volatile sig_atomic_t *stop);

#endif
