/* nodefile_internal.h: what the node-file parsers (nodefile*.c) share: the parse context
 * with its error message, value checks after conversion to float, and the node table's
 * growth. Not an API. */
#ifndef BLOBCAST_NODEFILE_INTERNAL_H
#define BLOBCAST_NODEFILE_INTERNAL_H

#include "nodefile.h"

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

typedef struct nf_ctx {
    const char *name;
    char *err;
    size_t errlen;
    uint32_t max_nodes;
    int64_t want_frame;                /* nf_opts.frame */
    int all_frames;                    /* nf_opts.all_frames */
    const volatile sig_atomic_t *stop; /* nf_opts.stop */
} nf_ctx;

/* 1 (with *rc = -ECANCELED and "NAME: interrupted" in err) when nf_opts.stop is set and
 * k is a multiple of 65536: the parsers' long loops ask it at every line or vertex. */
int nf_stopped(const nf_ctx *c, uint64_t k, int *rc);

/* "NAME:LINE: what" (line > 0) or "NAME: what"; returns -EINVAL. */
int nf_fail(const nf_ctx *c, long line, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

enum nf_value_kind { NF_COORD, NF_RADIUS, NF_STRENGTH, NF_ATTR };

/* Converts v to the float it is stored as and checks it for its kind (nodefile.h). Returns 0
 * with *out set, or -1 with a message naming the value in what. */
int nf_check_value(int kind, const char *label, double v, float *out, char *what, size_t n);

/* Appends a node (r, s: -1 for "not given"); -E2BIG past max_nodes. */
int nf_push(nf_data *d, const nf_ctx *c, const float p[3], float r, float s, float attr);

/* Parses a whole number token (strtod on a NUL-terminated copy); 0 or -1. */
int nf_parse_number(const char *tok, double *v);

/* Finds "key value" pairs in a comment or title (words threshold, radius, strength, time,
 * field) and stores those not yet set in d. */
void nf_scan_keywords(nf_data *d, const char *text, size_t len);

int nf_parse_csv(nf_data *d, const nf_ctx *c, const char *buf, size_t len);
int nf_parse_xyz(nf_data *d, const nf_ctx *c, const char *buf, size_t len);
int nf_parse_ply(nf_data *d, const nf_ctx *c, const unsigned char *buf, size_t len);
int nf_parse_vtk(nf_data *d, const nf_ctx *c, const unsigned char *buf, size_t len);

/* Byte order helpers for the binary formats. */
double nf_read_scalar(const unsigned char *p, int type, int big_endian);

/* Scalar types of PLY and VTK, with their sizes. */
enum nf_scalar {
    NF_T_NONE = 0,
    NF_T_I8,
    NF_T_U8,
    NF_T_I16,
    NF_T_U16,
    NF_T_I32,
    NF_T_U32,
    NF_T_I64,
    NF_T_U64,
    NF_T_F32,
    NF_T_F64,
};
int nf_scalar_size(int type);

#endif
