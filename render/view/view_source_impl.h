/* view_source_impl.h: struct view_source, private to view_source.c (the frames, the surface,
 * the controls) and view_source_open.c (opening and closing the inputs). The viewer's other
 * files use view.h's functions only.
 */
#ifndef BLOBCAST_VIEW_SOURCE_IMPL_H
#define BLOBCAST_VIEW_SOURCE_IMPL_H

#include "view.h"
#include "view_prefetch.h"

#include "dump.h"
#include "ring.h"

#include <time.h>

struct view_source {
    int kind;
    const view_config *cfg;
    char desc[512];
    frame *f;
    view_ratelimit bad_rl, err_rl;
    int stalled; /* a stall of the ring's producer was reported */
    int gone;    /* its death or close was reported (until it is live again) */
    uint64_t bad;
    /* the surface: --surface, toggled by the window's key; aniso_valid says scene->aniso
     * holds the current nodes' kernels (the frame's, or computed) */
    int surface, aniso_valid;
    aniso_stats ast;
    int ast_fresh; /* ast is the current frame's computation */
    /* ring */
    ring_reader *rr;
    unsigned char *buf;
    size_t cap;
    /* replay */
    dump_reader *dr;
    view_prefetch *pf; /* reads the next frame while this one is drawn (view_prefetch.c) */
    view_fetch fx;     /* the frame last taken from it */
    uint64_t count, next, shown;
    int paused, step_pending, paced, ended;
    double due, last_time;
    /* nodes */
    core_nodeset *nodes;
    frame *node_arrays; /* the file's arrays (nodes unused), for view_source_recolour */
    int nodes_given;
    core_nodeset *check; /* a frame's scene before it is taken (take_frame) */
    /* the producer's static scene (geom.h), and what the ring said of its producer */
    geom_stage geom;
    uint64_t geom_gen, epoch;
    ring_state last_state;
    uint64_t state_epoch; /* of the segment last_state was seen on */
    double state_since, reattached_at;
    time_t state_since_wall; /* the wall clock at that change, as a person reads it */
    double t_got;            /* view_now() when the ring reader returned (the end of the wait) */
    int ever_live;
    int absent_told; /* open_ring said the ring does not exist */
    double node_time;
    int node_has_time;
};

#endif
