/* watch.c: what `record` and `cat` share to follow a ring: the receive loop's state
 * (tool_recv), and the producer watch that turns a ring reader's observed producer state
 * (ring.h) into one-line events: a producer appearing, dying, closing, or being replaced by a
 * new run (a new epoch, possibly seen without ever observing the old one dead). */
#include "tool.h"

#include "ring.h"

#include "frame.h"
#include "xalloc.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void tool_watch_init(tool_watch *w)
{
    w->state = -1;
    w->epoch = 0;
    w->stalled = 0;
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
    /* A producer stopped (SIGSTOP) or hung still holds its lock: only its heartbeat says. */
    uint64_t age = state == RING_LIVE ? ring_reader_heartbeat_age(r) : 0;
    int stalled = ring_reader_stalled(r); /* slow is not stalled: see ring.h */
    if (!msg && stalled && !w->stalled) {
        snprintf(buf, cap,
                 "producer stalled %llu s (no heartbeat; pid %" PRId32 " stopped or hung?)",
                 (unsigned long long)(age / 1000000000u), ring_reader_producer_pid(r));
        msg = buf;
        w->stalled = 1;
    } else if (!msg && w->stalled && (state != RING_LIVE || !stalled)) {
        if (state == RING_LIVE)
            msg = "producer resumed";
        w->stalled = 0;
    }
    w->state = state;
    if (epoch)
        w->epoch = epoch;
    return msg;
}

int tool_reader_next(struct ring_reader *r, unsigned char **buf, size_t *cap, size_t *len,
                     uint64_t *seq, uint64_t *skipped, int timeout_ms)
{
    const size_t limit = frame_wire_max();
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

int tool_reader_problem(const char *cmd, const char *name, struct ring_reader *r, int rc,
                        tool_progress *rl)
{
    uid_t uid = 0;
    mode_t mode = 0;
    int known = ring_reader_owner(r, &uid, &mode) == 0;
    switch (rc) {
    case -EPROTO:
        /* The reader already waited its tick; say so at most once a second. */
        if (rl->next_ns == 0 || tool_progress_due(rl)) {
            rl->next_ns = tool_now_ns() + 1000000000ull;
            tool_note(cmd, "ring '%s': %s; waiting", name, ring_strerror(rc));
        }
        return 0;
    case RING_E_SHRUNK:
        tool_note(cmd, "ring '%s' was truncated by another process; reattaching", name);
        return 0;
    case RING_E_OWNER:
        return tool_fail(cmd, "ring '%s' is owned by uid %ld; refusing (--allow-owner to override)",
                         name, known ? (long)uid : -1L);
    case RING_E_MODE:
        return tool_fail(cmd,
                         "ring '%s' has mode %04o: other users may write it; refusing "
                         "(--allow-owner to override)",
                         name, known ? (unsigned)mode : 0u);
    case -EACCES:
    case -EPERM:
        if (known)
            return tool_fail(cmd, "cannot read ring '%s': %s (owned by uid %ld, mode %04o)", name,
                             ring_strerror(rc), (long)uid, (unsigned)mode);
        return tool_fail(cmd, "cannot read ring '%s': %s", name, ring_strerror(rc));
    default:
        return tool_fail(cmd, "reading ring '%s': %s", name, ring_strerror(rc));
    }
}

int tool_create_failed(const char *cmd, const char *name, int rc)
{
    uid_t uid;
    mode_t mode;
    if ((rc == -EACCES || rc == -EPERM) && ring_name_owner(name, &uid, &mode) == 0)
        return tool_fail(cmd,
                         "cannot create ring '%s': the segment there is owned by uid %ld (mode "
                         "%04o) and this user may not replace it (%s)",
                         name, (long)uid, (unsigned)mode, ring_strerror(rc));
    return tool_fail(cmd, "cannot create ring '%s': %s", name, ring_strerror(rc));
}

void tool_writer_note(const char *cmd, const char *name, struct ring_writer *w, uint64_t *seen)
{
    uint64_t n = ring_writer_recoveries(w);
    if (n == *seen)
        return;
    *seen = n;
    tool_note(cmd, "ring '%s' was %s by another process; made a new segment (epoch %016" PRIx64 ")",
              name, ring_writer_recovery_cause(w) == RING_E_CORRUPT ? "damaged" : "truncated",
              ring_writer_epoch(w));
}

int tool_recv_open(tool_recv *rv, const char *cmd, const char *name, const ring_reader_opts *opts,
                   int events_on_stdout)
{
    memset(rv, 0, sizeof *rv);
    rv->cmd = cmd;
    rv->name = name;
    rv->events_on_stdout = events_on_stdout;
    int rc = ring_reader_open_opts(&rv->r, name, opts);
    if (rc)
        return tool_fail(cmd, "cannot read ring '%s': %s", name, ring_strerror(rc));
    tool_catch_signals();
    rv->cap = 1 << 16;
    rv->buf = xmalloc(rv->cap);
    rv->f = frame_create(1024);
    tool_watch_init(&rv->watch);
    return TOOL_EXIT_OK;
}

int tool_recv_next(tool_recv *rv)
{
    rv->len = 0;
    rv->seq = rv->skipped = 0;
    int rc = tool_reader_next(rv->r, &rv->buf, &rv->cap, &rv->len, &rv->seq, &rv->skipped, 100);
    const char *ev = tool_watch_update(&rv->watch, rv->r, rv->msg, sizeof rv->msg);
    if (ev && rv->events_on_stdout) {
        printf("# %s\n", ev);
        fflush(stdout);
    } else if (ev) {
        tool_note(rv->cmd, "%s", ev);
    }
    if (rc == 0)
        return 1;
    if (rc == -EAGAIN || rc == -EINTR)
        return 0;
    return tool_reader_problem(rv->cmd, rv->name, rv->r, rc, &rv->problem_rl) ? -1 : 0;
}

void tool_recv_close(tool_recv *rv)
{
    ring_reader_destroy(rv->r);
    frame_destroy(rv->f);
    free(rv->buf);
    memset(rv, 0, sizeof *rv);
}
