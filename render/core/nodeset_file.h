/* nodeset_file.h: a node file (common/files/nodefile.h: CSV, PLY, legacy VTK, XYZ) as a node set,
 * with the defaults a bare file needs: a radius from the data when the file has none, and
 * the spacing that says whether a given radius is sane. */
#ifndef BLOBCAST_NODESET_FILE_H
#define BLOBCAST_NODESET_FILE_H

#include "nodefile.h"
#include "nodeset.h"

#include <stddef.h>
#include <stdint.h>

/* A radius this many times the median spacing or more draws a warning: each node's support
 * then holds ~(4/3) pi 8^3 ~ 2000 others, and a frame costs minutes. */
#define CORE_RADIUS_WARN_SPACINGS 8.0
/* A file without a radius gets this many times the median nearest-neighbour spacing. */
#define CORE_RADIUS_FROM_SPACING 2.0

typedef struct core_load_opts {
    float threshold, radius;           /* the caller's values; < 0 = not given */
    int64_t frame;                     /* frame of a multi-frame file; -1 = its first */
    nf_format format;                  /* NF_FORMAT_AUTO: by content, then extension */
    const volatile sig_atomic_t *stop; /* non-zero: give up (-ECANCELED), e.g. a signal's */
} core_load_opts;

core_load_opts core_load_opts_default(void);

enum core_radius_source {
    CORE_RADIUS_CALLER = 0, /* opts.radius */
    CORE_RADIUS_NODES,      /* every node had its own */
    CORE_RADIUS_HEADER,     /* the file's header or comments */
    CORE_RADIUS_SPACING,    /* estimated: CORE_RADIUS_FROM_SPACING x median spacing */
    CORE_RADIUS_BUILTIN,    /* 1: the nodes coincide, nothing to estimate from */
};

typedef struct core_load_info {
    nf_format format;
    int radius_source;    /* core_radius_source of the default radius */
    double radius;        /* the default radius given to nodes without one */
    double spacing;       /* median nearest-neighbour spacing (0: fewer than 2 distinct nodes) */
    double radius_median; /* median radius of the nodes as loaded */
    int64_t frame;        /* the frame loaded, -1 for a single-frame file */
    int64_t frame_lo, frame_hi;
    uint64_t frames;
    double time;
    int has_time;
} core_load_info;

/* Loads path into s (replacing its nodes). threshold: caller's, else the file's, else s's
 * own. Returns 0, or a negative code with "FILE[:LINE]: what" in err; a failed load leaves
 * s empty. info may be NULL. Prints nothing. */
int core_nodeset_load_file(core_nodeset *s, const char *path, const core_load_opts *o,
                           core_load_info *info, char *err, size_t errlen);

/* Fills s from a parsed file (as above, without reading). */
int core_nodeset_from_nodefile(core_nodeset *s, const nf_data *d, const char *name,
                               const core_load_opts *o, core_load_info *info, char *err,
                               size_t errlen);

#endif
