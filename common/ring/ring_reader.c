/* ring_reader.c: the readers of the ring (ring.h): attaching to the segment under a name,
 * copying the newest frame out of its seqlock slot, sleeping on the futex word, liveness and
 * stalls, reattaching to a restarted producer, and the scene record's reading. The protocol
 * and its argument are in ring.c's opening comment; the producer is there too.
 */
#include "ring.h"

#include "bc_assert.h"
#include "ring_layout.h"
#include "xalloc.h"

#include <errno.h>
#include <linux/futex.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define RING_TICK_MS 50    /* a registered sleeper checks liveness this often */
#define RING_TICK_RO_MS 5  /* a sleeper the producer cannot see polls this often */
#define RING_COPY_TRIES 64 /* torn copies in a row before waiting for the next frame */

struct ring_reader {
    char name[RING_NAME_MAX + 1];
    ring_segment seg; /* fd < 0: attached to nothing */
    ring_policy pol;
    ring_state state;
    uint64_t want;    /* lowest sequence number not yet returned from this run */
    uint64_t retries; /* torn or overwritten copies thrown away */
    uid_t owner;      /* of the segment last found under the name */
    mode_t mode;
    int owner_seen;
    uint64_t stall_t;     /* when the producer's process was last sampled (0: not since fresh) */
    uint64_t stall_ticks; /* its CPU time then */
    int stall_verdict;
};

/* Lets go of a segment that was truncated under the reader (ring_guard.c). */
static int reader_lost(ring_reader *r)
{
    ring_shm_detach(&r->seg);
    r->state = RING_ABSENT;
    return RING_E_SHRUNK;
}

static int reader_attached(const ring_reader *r)
{
    return r->seg.fd >= 0;
}

/* The state of the segment held, from its state word and its producer lock. */
static ring_state held_state(const ring_segment *s)
{
    /* pairs with the release store of sh_state in ring_writer_destroy */
    if (ring_load_acquire32(&ring_seg_header(s)->sh_state) == RING_SHM_CLOSED)
        return RING_CLOSED;
    int held = ring_shm_lock_held(s->fd);
    return held == 0 ? RING_DEAD : RING_LIVE; /* an error to ask is not proof of death */
}

static void reader_take(ring_reader *r, ring_segment *s)
{
    ring_shm_detach(&r->seg);
    r->seg = *s;
    /* pairs with the release store of sh_head in ring_writer_commit */
    uint64_t head = ring_load_acquire64(&ring_seg_header(&r->seg)->sh_head);
    /* The newest frame at attach time counts as new: a viewer wants a picture at once. */
    r->want = head == RING_HEAD_NONE ? 0 : head;
    r->state = held_state(&r->seg);
}

/* Looks at the name again: attaches, reattaches to a new producer's segment, or refreshes
 * the state of the one held. Returns 0, or -EPROTO or a refusal (-EACCES, -EPERM,
 * RING_E_OWNER, RING_E_MODE): then nothing is held. */
static int reader_refresh(ring_reader *r)
{
    ring_segment s;
    if (reader_attached(r)) {
        int same = ring_shm_same_file(r->name, r->seg.dev, r->seg.ino);
        if (same != 0) { /* ours, or the name is gone (closed, removed): keep what we hold */
            r->state = held_state(&r->seg);
            return 0;
        }
    }
    uid_t uid = (uid_t)-1;
    mode_t mode = 0;
    int rc = ring_shm_attach(&s, r->name, &r->pol, &uid, &mode);
    if (uid == (uid_t)-1 && rc != -ENOENT) /* not opened (-EACCES): ask the directory */
        ring_name_owner(r->name, &uid, &mode);
    if (uid != (uid_t)-1) {
        r->owner = uid;
        r->mode = mode;
        r->owner_seen = 1;
    }
    if (rc == 0) {
        reader_take(r, &s);
        return 0;
    }
    if (rc == -EPROTO || rc == -EACCES || rc == -EPERM || rc == RING_E_OWNER || rc == RING_E_MODE) {
        /* Refused: whatever was held, the name now holds something we will not read. */
        ring_shm_detach(&r->seg);
        r->state = RING_ABSENT;
        return rc;
    }
    /* -ENOENT (or it vanished in between): keep the old segment if any */
    if (reader_attached(r))
        r->state = held_state(&r->seg);
    else
        r->state = RING_ABSENT;
    return 0;
}

/* One attempt at the newest frame not yet returned: 0, -EAGAIN (none), -ENOBUFS, -EPROTO. */
static int reader_copy(ring_reader *r, void *buf, size_t cap, size_t *len, uint64_t *seq,
                       uint64_t *skipped)
{
    const struct ring_shm_header *h = ring_seg_header(&r->seg);
    /* pairs with the release store of sh_head in ring_writer_commit */
    uint64_t head = ring_load_acquire64(&h->sh_head);
    uint64_t head0 = head;
    int disagree = 0; /* tries where head stayed put but its slot held another frame */
    for (int t = 0; t < RING_COPY_TRIES; t++) {
        if (head == RING_HEAD_NONE)
            return -EAGAIN;
        if (head + 1 < r->want) {
            /* head moved back past the last frame returned: within one run it only grows,
             * so it was forged before (a write that put head far ahead and dressed its slot
             * to match) or is forged now. Waiting for head to catch up could take forever:
             * take the frame it names now, as after a reattach. */
            r->want = head;
        }
        if (head < r->want)
            return -EAGAIN;
        const struct ring_shm_slot *s = ring_seg_slot(&r->seg, head);
        /* pairs with the release store of the even sh_seq in ring_writer_commit */
        uint64_t s1 = ring_load_acquire64(&s->sh_seq);
        int rc = 0;
        uint64_t n = 0;
        if (s1 == 2 * head + 2) {
            n = ring_load_relaxed64(&s->sh_len); /* ordered by the acquire load of sh_seq */
            if (n > r->seg.g.max_payload)
                rc = -EPROTO;
            else if (n > cap)
                rc = -ENOBUFS;
            else if (n) {
                /* both bounds were just checked: a frame never overruns its slot or buf */
                BC_ASSERT(n <= cap && r->seg.g.slot_header_size + n <= r->seg.g.stride);
                memcpy(buf, (const uint8_t *)s + r->seg.g.slot_header_size, (size_t)n);
            }
            /* pairs with the producer's release fence after its odd store in begin */
            ring_fence_acquire();
            /* the recheck: ordered after the copy by the fence above */
            if (ring_load_relaxed64(&s->sh_seq) == s1) {
                if (rc == -ENOBUFS && len)
                    *len = (size_t)n;
                if (rc)
                    return rc;
                if (len)
                    *len = (size_t)n;
                if (seq)
                    *seq = head;
                if (skipped)
                    *skipped = head - r->want;
                r->want = head + 1;
                return 0;
            }
        }
        r->retries++;
        /* pairs with the release store of sh_head in ring_writer_commit */
        head = ring_load_acquire64(&h->sh_head);
        if (head == head0 && s1 != 2 * head + 2)
            disagree++;
    }
    /* The slot of head is never the one being written (n >= 2), so a head that stays put
     * while its slot holds another frame is not a race: the counter is corrupt. */
    if (disagree == RING_COPY_TRIES) { /* the segment is not to be trusted: let go of it */
        ring_shm_detach(&r->seg);
        r->state = RING_ABSENT;
        return -EPROTO;
    }
    return -EAGAIN; /* lapped again and again (or a producer gone mad): wait for the next */
}

/* 1 when a frame newer than the last one returned is there (no copy), else 0. */
static int reader_peek(const ring_reader *r)
{
    /* pairs with the release store of sh_head in ring_writer_commit */
    uint64_t head = ring_load_acquire64(&ring_seg_header(&r->seg)->sh_head);
    return head != RING_HEAD_NONE && (head >= r->want || head + 1 < r->want); /* see copy */
}

/* Sleeps until the producer publishes (or closes), or ms pass. */
static void reader_sleep(ring_reader *r, int ms)
{
    struct ring_shm_readers *rw = r->seg.readers;
    if (!rw && ms > RING_TICK_RO_MS)
        ms = RING_TICK_RO_MS;
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    ring_au32 *word = rw ? &rw->sh_futex : (ring_au32 *)&r->seg.readers_ro->sh_futex;
    /* pairs with the producer's seq_cst exchange of sh_futex after its head store */
    uint32_t v = ring_load_seqcst32(word);
    /* pairs with the release store of sh_head: a frame that came meanwhile needs no sleep */
    if (reader_peek(r))
        return;
    if (rw && !(v & RING_FUTEX_SLEEPER)) {
        /* pairs with the producer's exchange: fails if a frame came since the load above */
        if (!ring_cas_seqcst32(word, v, v | RING_FUTEX_SLEEPER))
            return;
        v |= RING_FUTEX_SLEEPER;
    }
    ring_futex(word, FUTEX_WAIT, v, &ts);
}

/* The reader's loop: try, wait a tick, check liveness and the name, until a frame comes or
 * the time is up. With peek set it only waits for a frame, copying nothing (ring_reader_wait).
 * A corrupt segment (-EPROTO) does not end the wait early: it is looked at again every tick
 * and reported at the deadline, so that callers that loop on this cannot spin. */
static int reader_loop(ring_reader *r, int peek, void *buf, size_t cap, size_t *len, uint64_t *seq,
                       uint64_t *skipped, int timeout_ms)
{
    uint64_t start = ring_now_mono_ns();
    uint64_t deadline = timeout_ms < 0 ? UINT64_MAX : start + (uint64_t)timeout_ms * 1000000u;
    for (;;) {
        int bad = 0; /* -EPROTO this turn */
        if (!reader_attached(r)) {
            int rc = reader_refresh(r);
            if (rc == -EPROTO)
                bad = rc;
            else if (rc)
                return rc;
        }
        if (reader_attached(r)) {
            int rc = -EAGAIN;
            if (peek)
                rc = reader_peek(r) ? 0 : -EAGAIN;
            else
                rc = reader_copy(r, buf, cap, len, seq, skipped);
            if (ring_shm_lost(&r->seg))
                return reader_lost(r); /* the copy may hold the guard's zeros: dropped */
            if (rc == -EPROTO)
                bad = rc;
            else if (rc != -EAGAIN)
                return rc;
            /* pairs with the release store of sh_state in ring_writer_destroy */
            if (reader_attached(r) &&
                ring_load_acquire32(&ring_seg_header(&r->seg)->sh_state) == RING_SHM_CLOSED)
                r->state = RING_CLOSED;
        }
        uint64_t now = ring_now_mono_ns();
        if (now >= deadline) {
            if (bad)
                return bad;
            /* Out of time: make the state current before saying why nothing came. */
            int rc = reader_refresh(r);
            return rc ? rc : -EAGAIN;
        }
        uint64_t left_ms = (deadline - now + 999999u) / 1000000u;
        int ms = left_ms < RING_TICK_MS ? (int)left_ms : RING_TICK_MS;
        uint64_t before = now;
        if (!bad && reader_attached(r) && r->state == RING_LIVE) {
            reader_sleep(r, ms);
        } else {
            /* Nobody will wake us: a dead, closed, absent or corrupt producer. Look again
             * soon. */
            struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
            nanosleep(&ts, NULL);
        }
        if (reader_attached(r) && ring_shm_lost(&r->seg))
            return reader_lost(r);
        /* A sleep that ran its course is the cue to check liveness and the name. */
        if (reader_attached(r) &&
            (ring_now_mono_ns() - before >= (uint64_t)ms * 1000000u || r->state != RING_LIVE)) {
            int rc = reader_refresh(r);
            if (rc && rc != -EPROTO)
                return rc;
        }
    }
}

int ring_reader_open(ring_reader **out, const char *name)
{
    return ring_reader_open_opts(out, name, NULL);
}

int ring_reader_open_opts(ring_reader **out, const char *name, const ring_reader_opts *opts)
{
    if (!out)
        return -EINVAL;
    *out = NULL;
    if (!ring_name_valid(name))
        return -EINVAL;
    ring_reader *r = xcalloc(1, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->seg = (ring_segment){.fd = -1, .guard = -1, .guard_rw = -1};
    r->pol.allow_owner = opts && opts->allow_owner;
    r->state = RING_ABSENT;
    reader_refresh(r); /* a bad or refused segment now is reported by ring_reader_next */
    *out = r;
    return 0;
}

int ring_reader_next(ring_reader *r, void *buf, size_t cap, size_t *len, uint64_t *seq,
                     uint64_t *skipped, int timeout_ms)
{
    if (!r || (!buf && cap))
        return -EINVAL;
    return reader_loop(r, 0, buf, cap, len, seq, skipped, timeout_ms);
}

int ring_reader_wait(ring_reader *r, int timeout_ms)
{
    if (!r)
        return -EINVAL;
    return reader_loop(r, 1, NULL, 0, NULL, NULL, NULL, timeout_ms);
}

ring_state ring_reader_state(const ring_reader *r)
{
    return r ? r->state : RING_ABSENT;
}

ring_state ring_reader_poll(ring_reader *r)
{
    if (!r)
        return RING_ABSENT;
    reader_refresh(r);
    return r->state;
}

uint64_t ring_reader_epoch(const ring_reader *r)
{
    return r && reader_attached(r) ? r->seg.g.epoch : 0;
}

int32_t ring_reader_producer_pid(const ring_reader *r)
{
    return r && reader_attached(r) ? r->seg.g.pid : 0;
}

size_t ring_reader_max_payload(const ring_reader *r)
{
    return r && reader_attached(r) ? (size_t)r->seg.g.max_payload : 0;
}

uint64_t ring_reader_retries(const ring_reader *r)
{
    return r ? r->retries : 0;
}

int ring_reader_owner(const ring_reader *r, uid_t *uid, mode_t *mode)
{
    if (!r || !r->owner_seen)
        return -ENOENT;
    if (uid)
        *uid = r->owner;
    if (mode)
        *mode = r->mode;
    return 0;
}

uint64_t ring_reader_heartbeat_age(const ring_reader *r)
{
    if (!r || !reader_attached(r))
        return 0;
    /* informational: atomicity only, as the producer stores it */
    uint64_t hb = ring_load_relaxed64(&ring_seg_header(&r->seg)->sh_heartbeat_ns);
    uint64_t now = ring_now_mono_ns();
    if (ring_shm_lost(&r->seg))
        return 0;
    return now > hb ? now - hb : 0;
}

int ring_reader_stalled(ring_reader *r)
{
    if (!r || !reader_attached(r) || r->state != RING_LIVE ||
        ring_reader_heartbeat_age(r) <= RING_STALL_NS) {
        if (r)
            r->stall_t = 0;
        return 0;
    }
    uint64_t now = ring_now_mono_ns();
    if (r->stall_t == 0 || now - r->stall_t >= 250000000u) {
        uint64_t ticks = 0;
        char st = 0;
        int rc = ring_proc_sample(r->seg.g.pid, r->seg.g.start_ns, &ticks, &st);
        /* the first sample alone cannot tell slow from hung, unless stopped or unseen */
        r->stall_verdict = ring_proc_stalled(r->stall_t != 0, r->stall_ticks, rc, ticks, st) &&
                           (r->stall_t != 0 || rc || st == 'T' || st == 't');
        r->stall_ticks = ticks;
        r->stall_t = now;
    }
    return r->stall_verdict;
}

void ring_reader_destroy(ring_reader *r)
{
    if (!r)
        return;
    ring_shm_detach(&r->seg);
    free(r);
}

int ring_reader_scene(const ring_reader *r, void *buf, size_t cap, size_t *len)
{
    if (!r || !len || (!buf && cap))
        return -EINVAL;
    *len = 0;
    if (!reader_attached(r))
        return -ENOENT;
    if (r->seg.g.abi_minor < 1)
        return 0;
    const ring_au32 *slen = (const ring_au32 *)(r->seg.base + RING_SCENE_OFFSET);
    /* pairs with the release store in ring_writer_set_scene */
    uint32_t n = ring_load_acquire32(slen);
    if (n > RING_SCENE_MAX)
        return -EPROTO;
    if (n > cap) {
        *len = n;
        return -ENOBUFS;
    }
    memcpy(buf, r->seg.base + RING_SCENE_DATA_OFFSET, n);
    if (ring_guard_lost(r->seg.guard))
        return -EPROTO; /* shrunk under us: the copy may hold the guard's zeros */
    *len = n;
    return 0;
}
