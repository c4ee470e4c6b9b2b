/* view_prefetch.h: a replay's next frame read, decoded and made a node set on a thread of
 * its own, one frame ahead (view_prefetch.c says how and what stays as it was). */
#ifndef BLOBCAST_VIEW_PREFETCH_H
#define BLOBCAST_VIEW_PREFETCH_H

#include "dump.h"
#include "view.h"

#define VIEW_FETCH_NOT_DONE (-1000)

/* What a frame's node set depends on besides the frame: the caller's quantity to colour by,
 * field and surface. */
typedef struct view_fetch_key {
    char colour_by[FRAME_NAME_MAX];
    core_field field;
    int surface; /* view_surface */
} view_fetch_key;

/* One frame's fetch. f and check are buffers that take swaps with the prefetcher's own (the
 * caller owns what it holds after the call). rc: dump_reader_frame's, err: the reader's
 * error text after it. nodes_rc: core_nodeset_from_frame's into check (with key), or
 * VIEW_FETCH_NOT_DONE where it was not run (rc != 0, mesh_out, beyond --max-memory, a
 * different key). lists: view_lists_over_memory's on check, lists_msg its message, or
 * VIEW_FETCH_NOT_DONE (the surface changes the node set first, or not built). */
typedef struct view_fetch {
    frame *f;
    core_nodeset *check;
    int rc;
    char err[256];
    int nodes_rc;
    int lists;
    char lists_msg[256];
    view_fetch_key key;
} view_fetch;

typedef struct view_prefetch view_prefetch;

/* A prefetcher reading dr (which only it uses from now on, until destroy) for cfg. The
 * thread starts at the first request. */
view_prefetch *view_prefetch_create(dump_reader *dr, const view_config *cfg);
/* Frame k into out, for key: the prefetched one when it was frame k (waiting for it to
 * finish), else read now on the caller's thread (a prefetch of another frame is waited for
 * and dropped). Main thread only. */
void view_prefetch_take(view_prefetch *p, uint64_t k, const view_fetch_key *key, view_fetch *out);
/* Names frame k for key as the next to read. The worker starts on it at view_prefetch_start
 * (the viewer calls that once the frame being drawn has finished its CPU preparation, so
 * that the read does not share the cores with it), or here at once with
 * BLOBCAST_VIEW_READ_AHEAD=early (a measurement switch: the ninth round's timing). A later
 * request replaces one not started. Without a thread (pthread_create failed) nothing
 * happens and take reads it. Main thread only. */
void view_prefetch_request(view_prefetch *p, uint64_t k, const view_fetch_key *key);
/* Starts the request not yet started on the worker (after any job in flight). Returns 1
 * when it started one, 0 when none was waiting (NULL: 0). Main thread only. */
int view_prefetch_start(view_prefetch *p);
/* Joins the worker after the job in flight, frees its buffers. NULL is a no-op. */
void view_prefetch_destroy(view_prefetch *p);

#endif
