/* watch.c: turns a ring reader's observed producer state (ring.h) into one-line events for
 * `record` and `cat`: a producer appearing, dying, closing, or being replaced by a new run
 * (a new epoch, possibly seen without ever observing the old one dead). */
#include "tool.h"

#include "ring.h"

#include "frame.h"
#include "xalloc.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

void tool_watch_init(tool_watch *w)
{
    w->state = -1;
    w->epoch = 0;
}

const char *tool_watch_update(tool_watch *w, struct ring_reader *r, char *buf, size_t cap)
{
    int state = (int)ring_reader_state(r);
    uint64_t epoch = ring_reader_epoch(r);
    const char *msg = NULL;
    if (state == RING_LIVE && (w->state != RING_LIVE || epoch != w->epoch)) {
        if (w->state == -1 || w->state == RING_ABSENT || w->epoch == 0)
            snprintf(buf, cap, "producer live (epoch %016" PRIx64 ")", epoch);
        else
            snprintf(buf, cap, "producer restarted (epoch %016" PRIx64 ")", epoch);
        msg = buf;
    } else if (state != w->state) {
        switch (state) {
        case RING_ABSENT:
            msg = "no producer yet; waiting";
            break;
        case RING_DEAD:
            msg = "producer died; waiting for a new one";
            break;
        case RING_CLOSED:
            msg = "producer closed the ring; waiting for a new one";
            break;
        default:
            break;
        }
        if (state == RING_ABSENT && w->state != -1)
            msg = "ring gone; waiting for a producer";
    }
    w->state = state;
    if (epoch)
        w->epoch = epoch;
    return msg;
}

int tool_reader_next(struct ring_reader *r, unsigned char **buf, size_t *cap, size_t *len,
                     uint64_t *seq, uint64_t *skipped, int timeout_ms)
{
    const size_t limit = frame_wire_size(FRAME_MAX_NODES, 1);
    for (;;) {
        *len = 0;
        int rc = ring_reader_next(r, *buf, *cap, len, seq, skipped, timeout_ms);
        if (rc != -ENOBUFS)
            return rc;
        size_t need = *len > *cap ? *len : *cap * 2;
        if (need > limit || *cap >= limit)
            return rc;
        free(*buf);
        *cap = need;
        *buf = xmalloc(need);
    }
}
