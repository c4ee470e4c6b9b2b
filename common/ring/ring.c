/* ring.c: one producer, many readers, overwrite-oldest, over a named shared-memory segment.
 *
 * The idea. Frames go round n slots (n a power of two): frame k lives in slot k mod n.
 * Each slot is a seqlock. The producer never waits for anyone: it overwrites the oldest
 * slot whether or not somebody is reading it, and a reader finds out afterwards that its
 * copy was overwritten and tries again with the newest frame. Nothing readers do can slow
 * the producer down beyond one wake-up call per round of sleeping readers.
 *
 * Producer, frame k (ring_writer_begin / ring_writer_commit):
 *   slot.seq = 2k+1            relaxed, then a release fence (odd: being written)
 *   payload, slot.len          plain / relaxed stores
 *   slot.seq = 2k+2            release (even: frame k complete)
 *   head = k                   release
 *   futex word = new even value (exchange); if it had the sleeper bit: FUTEX_WAKE(all)
 * Reader (ring_reader_next):
 *   h = head                   acquire; nothing new if h < the next seq it wants
 *   s1 = slot(h).seq           acquire; must be 2h+2, else reload head and retry
 *   len = slot.len             validated against the max_payload of the reader's own copy
 *   copy len bytes out
 *   acquire fence; s2 = slot.seq; s2 != s1 means the copy may be torn: retry from newest
 * The fences make the classic seqlock argument work (Boehm, "Can seqlocks get along with
 * programming language memory models?", MSPC 2012): if the copy read any byte of a later
 * frame, the writer's release fence after its odd store synchronises with the reader's
 * acquire fence, so s2 sees at least the odd store and the copy is thrown away. As in the
 * Linux kernel's seqlocks the payload itself is copied with plain memcpy; the copy is only
 * ever used after the recheck says it is consistent. So a returned frame is never torn.
 *
 * Invariants. head is the newest complete frame (RING_HEAD_NONE before the first); the slot
 * of head is never the one being written (n >= 2), so a producer killed mid-write leaves
 * the newest complete frame readable. Sequence numbers count from 0 per producer run; a new
 * run is a new segment with a new random epoch. A reader uses only its validated copy of
 * the geometry (ring_shm.c); from the live segment it loads just head, a slot's seq and
 * len, the state word and the futex word, and checks len before it uses it. Nothing readers
 * write (only the futex word) can do more to the producer than cost it a wake-up call.
 *
 * Waiting. A reader with nothing to read sleeps in FUTEX_WAIT on the futex word (a shared,
 * inter-process futex) for at most 50 ms, then checks liveness (ring_shm.c: the producer's
 * OFD lock) and whether the name now names another segment (a restarted producer), and
 * reattaches by itself. The futex word sits on the readers' page (page 1), the only part
 * of the segment readers map writable, because a sleeper announces itself in it: it loads
 * the word, checks head once more, sets bit 0 with a compare-and-swap (which fails if the
 * producer published in between) and sleeps on the value with the bit. The producer, after
 * storing head, exchanges the word for a fresh even value and makes the FUTEX_WAKE call only
 * when the old value had the bit: one wake per round of sleepers, none when nobody sleeps,
 * and never a wait. Both sides use sequentially consistent operations (each stores one
 * location and then reads another: a Dekker handshake), so either the sleeper sees the new
 * frame or the producer sees the bit. A reader that may only read the segment cannot set
 * the bit; it sleeps 5 ms at a time instead.
 *
 * Hostile segments. A segment that fails validation, or whose head disagrees with its slot,
 * is looked at again once per tick and reported only at the caller's deadline, so that a
 * caller looping on ring_reader_next sleeps instead of spinning. Whose a segment is and its
 * mode are checked before it is mapped (ring_shm.c). A segment truncated under its mappings
 * turns SIGBUS into a flag (ring_guard.c): every access that matters is followed by a look
 * at the flag, a reader then drops what it read and lets go, and the producer puts a fresh
 * segment (new epoch, the scene record written again) in place, as if it had restarted.
 *
 * This file holds the producer and the scene record's writing; ring_reader.c the readers.
 */
#include "ring.h"

#include "bc_assert.h"
#include "bc_clock.h"
#include "ring_layout.h"
#include "xalloc.h"

#include <errno.h>
#include <limits.h>
#include <linux/futex.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <time.h>
#include <unistd.h>

#define RING_DEFAULT_SLOTS 8u
#define RING_DEFAULT_PAYLOAD                                                                       \
    ((((size_t)80 + (size_t)100000 * 20) + RING_PAGE - 1) / RING_PAGE * RING_PAGE)

static uint64_t now_coarse_ns(void)
{
    return bc_clock_ns(CLOCK_MONOTONIC_COARSE);
}

#define RING_ERROR_CHECK(name, value, msg) BC_ERROR_CHECK(BC_ERR_RING, name, value)
RING_ERRORS(RING_ERROR_CHECK)

const char *ring_strerror(int err)
{
    switch (err) {
        RING_ERRORS(BC_ERROR_CASE)
    default:
        return err < 0 ? strerror(-err) : "unknown ring error";
    }
}

/* ---------------------------------------------------------------- producer */

struct ring_writer {
    char name[RING_NAME_MAX + 1];
    ring_shm_created seg;     /* seg.base NULL: lost and not yet replaced */
    struct ring_shm_ident id; /* geometry of every segment this writer makes */
    mode_t mode;
    struct ring_shm_header *hdr;
    struct ring_shm_readers *readers;
    uint8_t *slots;
    uint32_t mask;
    uint64_t stride, max_payload;
    uint64_t next;        /* sequence number of the next frame */
    int open;             /* ring_writer_begin called, commit pending */
    uint64_t recoveries;  /* segments found truncated or damaged and replaced */
    int cause;            /* why the last one was: RING_E_SHRUNK or RING_E_CORRUPT */
    unsigned char *scene; /* ring_writer_set_scene's bytes, written again into a new segment */
    size_t scene_len;
};

static void writer_put_scene(ring_writer *w);

/* Makes a fresh segment (new epoch, sequence numbers from 0) and puts it under the name. */
static int writer_make_segment(ring_writer *w)
{
    w->id.epoch = 0;
    while (w->id.epoch == 0)
        if (getrandom(&w->id.epoch, sizeof w->id.epoch, 0) != (ssize_t)sizeof w->id.epoch)
            w->id.epoch = ring_now_mono_ns() ^ ((uint64_t)getpid() << 32);
    w->id.start_ns = bc_clock_ns(CLOCK_REALTIME);
    w->id.producer_pid = (int32_t)getpid();
    int rc = ring_shm_create(&w->seg, w->name, &w->id, w->mode);
    if (rc) {
        w->seg = (ring_shm_created){.fd = -1, .guard = -1};
        return rc;
    }
    w->hdr = (struct ring_shm_header *)w->seg.base;
    w->readers = (struct ring_shm_readers *)(w->seg.base + RING_READERS_OFFSET);
    w->slots = w->seg.base + RING_SLOTS_OFFSET;
    w->next = 0;
    w->open = 0;
    writer_put_scene(w);
    return 0;
}

/* Lets go of the current segment: off the name (if it is still ours), unmapped, closed. */
static void writer_drop_segment(ring_writer *w)
{
    if (!w->seg.base)
        return;
    char path[sizeof RING_SHM_DIR + sizeof RING_SHM_PREFIX + RING_NAME_MAX + 2];
    /* Unlink while the lock is still held, and only if the name is still ours. */
    if (ring_shm_path(path, sizeof path, w->name) == 0 &&
        ring_shm_same_file(w->name, w->seg.dev, w->seg.ino) == 1)
        unlink(path);
    ring_guard_remove(w->seg.guard);
    munmap(w->seg.base, w->seg.size);
    close(w->seg.fd);
    w->seg = (ring_shm_created){.fd = -1, .guard = -1};
}

/* The segment is gone, was truncated under us (ring_guard.c) or its header was damaged:
 * replace it. */
static int writer_recover(ring_writer *w)
{
    w->cause = w->seg.base && !ring_guard_lost(w->seg.guard) ? RING_E_CORRUPT : RING_E_SHRUNK;
    writer_drop_segment(w);
    int rc = writer_make_segment(w);
    if (rc == 0)
        w->recoveries++;
    return rc;
}

/* 1 when the header page no longer says what this producer wrote: someone with write access
 * scribbled on it. New readers would refuse the segment for good (they validate the ident),
 * and a state word that says closed makes attached readers stop waiting on the futex, so
 * the producer puts a fresh segment in place, as after a shrink. */
static int writer_damaged(const ring_writer *w)
{
    /* only this producer stores these fields: relaxed loads see its own stores */
    return memcmp(&w->hdr->id, &w->id, sizeof w->id) != 0 ||
           ring_load_relaxed32(&w->hdr->sh_abi) != RING_ABI_WORD ||
           ring_load_relaxed32(&w->hdr->sh_state) != RING_SHM_RUNNING; /* same */
}

static int writer_lost(const ring_writer *w)
{
    return !w->seg.base || ring_guard_lost(w->seg.guard) || writer_damaged(w);
}

int ring_writer_create(ring_writer **out, const char *name, const ring_writer_opts *opts)
{
    if (!out)
        return -EINVAL;
    *out = NULL;
    if (!ring_name_valid(name))
        return -EINVAL;
    ring_writer_opts o = opts ? *opts : (ring_writer_opts){0};
    if (o.slots == 0)
        o.slots = RING_DEFAULT_SLOTS;
    if (o.max_payload == 0)
        o.max_payload = RING_DEFAULT_PAYLOAD;
    if (o.mode == 0)
        o.mode = 0600;
    if (o.slots < 4 || o.slots > RING_SLOTS_MAX || (o.slots & (o.slots - 1)) ||
        o.max_payload > RING_PAYLOAD_LIMIT || (o.mode & ~(mode_t)RING_MODE_MAX) ||
        (o.mode & 0600) != 0600)
        return -EINVAL;

    ring_writer *w = xcalloc(1, sizeof *w);
    w->id = (struct ring_shm_ident){
        .magic = RING_MAGIC,
        .byte_order = RING_BYTE_ORDER,
        .header_size = sizeof(struct ring_shm_header),
        .slot_header_size = sizeof(struct ring_shm_slot),
        .slots = o.slots,
        .max_payload = o.max_payload,
    };
    w->id.slot_stride = (sizeof(struct ring_shm_slot) + o.max_payload + RING_CACHE_LINE - 1) /
                        RING_CACHE_LINE * RING_CACHE_LINE;
    w->id.total_size = RING_SLOTS_OFFSET + (uint64_t)o.slots * w->id.slot_stride;
    w->mode = o.mode;
    snprintf(w->name, sizeof w->name, "%s", name);
    w->mask = o.slots - 1;
    w->stride = w->id.slot_stride;
    w->max_payload = o.max_payload;
    int rc = writer_make_segment(w);
    if (rc) {
        free(w);
        return rc;
    }
    *out = w;
    return 0;
}

static struct ring_shm_slot *writer_slot(const ring_writer *w, uint64_t seq)
{
    BC_ASSERT(w->seg.base &&
              (size_t)(seq & w->mask) * w->stride + w->stride <= w->seg.size - RING_SLOTS_OFFSET);
    return (struct ring_shm_slot *)(w->slots + (size_t)(seq & w->mask) * w->stride);
}

int ring_writer_begin(ring_writer *w, void **payload, size_t *cap)
{
    if (!w || !payload)
        return -EINVAL;
    if (!w->seg.base) { /* a replacement failed before: try again */
        int rc = writer_recover(w);
        if (rc)
            return rc;
    }
    struct ring_shm_slot *s = writer_slot(w, w->next);
    if (!w->open) {
        /* pairs with the reader's reload of sh_seq after its acquire fence */
        ring_store_relaxed64(&s->sh_seq, 2 * w->next + 1);
        /* pairs with the reader's acquire fence: odd seq visible before any payload byte */
        ring_fence_release();
        if (writer_lost(w)) { /* truncated since the last frame: a new segment first */
            int rc = writer_recover(w);
            if (rc)
                return rc;
            s = writer_slot(w, w->next);
            /* pairs as above, in the new segment */
            ring_store_relaxed64(&s->sh_seq, 2 * w->next + 1);
            ring_fence_release(); /* same */
        }
        w->open = 1;
    }
    *payload = (uint8_t *)s + sizeof *s;
    if (cap)
        *cap = (size_t)w->max_payload;
    return 0;
}

int ring_writer_commit(ring_writer *w, size_t len, uint64_t *seq)
{
    if (!w || !w->open || !w->seg.base)
        return -EINVAL;
    if (len > w->max_payload)
        return -EMSGSIZE;
    BC_ASSERT(sizeof(struct ring_shm_slot) + len <= w->stride); /* the frame fits its slot */
    uint64_t k = w->next;
    struct ring_shm_slot *s = writer_slot(w, k);
    /* ordered before the even seq by the release store below; read relaxed after it */
    ring_store_relaxed64(&s->sh_len, len);
    /* pairs with the reader's acquire load of sh_seq: payload and len complete */
    ring_store_release64(&s->sh_seq, 2 * k + 2);
    /* pairs with the reader's acquire load of sh_head */
    ring_store_release64(&w->hdr->sh_head, k);
    /* informational (ring_info_get): atomicity only; the coarse clock costs ~nothing */
    ring_store_relaxed64(&w->hdr->sh_heartbeat_ns, now_coarse_ns());
    /* pairs with the sleeper's seq_cst load and compare-and-swap of sh_futex: either it sees
     * this new value (and then the new head), or we see its sleeper bit and wake it */
    uint32_t old = ring_exchange_seqcst32(&w->readers->sh_futex, (uint32_t)(k + 1) << 1);
    if (old & RING_FUTEX_SLEEPER)
        ring_futex(&w->readers->sh_futex, FUTEX_WAKE, INT_MAX, NULL);
    w->open = 0;
    if (writer_lost(w)) { /* truncated while the frame was written: its bytes are gone */
        int rc = writer_recover(w);
        return rc ? rc : RING_E_FRAME_LOST;
    }
    w->next = k + 1;
    if (seq)
        *seq = k;
    return 0;
}

int ring_writer_publish(ring_writer *w, const void *data, size_t len, uint64_t *seq)
{
    if (!w || (!data && len))
        return -EINVAL;
    if (len > w->max_payload)
        return -EMSGSIZE;
    int rc = RING_E_FRAME_LOST;
    /* A second try when the segment was truncated under the first (commit replaced it). */
    for (int attempt = 0; attempt < 2 && rc == RING_E_FRAME_LOST; attempt++) {
        void *p;
        rc = ring_writer_begin(w, &p, NULL);
        if (rc)
            return rc;
        if (len)
            memcpy(p, data, len);
        rc = ring_writer_commit(w, len, seq);
    }
    return rc;
}

size_t ring_writer_max_payload(const ring_writer *w)
{
    return w ? (size_t)w->max_payload : 0;
}

uint64_t ring_writer_recoveries(const ring_writer *w)
{
    return w ? w->recoveries : 0;
}

int ring_writer_recovery_cause(const ring_writer *w)
{
    return w && w->recoveries ? w->cause : 0;
}

uint64_t ring_writer_epoch(const ring_writer *w)
{
    return w && w->seg.base ? w->id.epoch : 0;
}

void ring_writer_heartbeat(ring_writer *w)
{
    if (!w || w->open)
        return;
    if (w->seg.base) /* informational (ring_info_get): atomicity only */
        ring_store_relaxed64(&w->hdr->sh_heartbeat_ns, now_coarse_ns());
    if (writer_lost(w))
        writer_recover(w); /* on failure the next begin tries again and reports it */
}

void ring_writer_destroy(ring_writer *w)
{
    if (!w)
        return;
    if (w->seg.base && !writer_lost(w)) {
        /* pairs with the reader's acquire load of sh_state */
        ring_store_release32(&w->hdr->sh_state, RING_SHM_CLOSED);
        /* pairs with the sleeper's load and compare-and-swap of sh_futex, as in commit; the
         * wake goes out whatever the old value, for sleepers that cannot set the bit */
        ring_exchange_seqcst32(&w->readers->sh_futex, (uint32_t)(w->next + 1) << 1);
        ring_futex(&w->readers->sh_futex, FUTEX_WAKE, INT_MAX, NULL);
    }
    writer_drop_segment(w);
    free(w->scene);
    free(w);
}

/* The scene record: written once per run into the header page's free half. The bytes go
 * first, then the length with a release store; a reader that acquires a non-zero length
 * sees complete bytes, and they never change afterwards (a new run is a new segment). */
_Static_assert(RING_SCENE_BYTES == RING_SCENE_MAX, "ring.h and ring_layout.h agree");

/* Writes the kept scene record into the current segment (a new one after a shrink). */
static void writer_put_scene(ring_writer *w)
{
    if (!w->scene || !w->seg.base)
        return;
    ring_au32 *slen = (ring_au32 *)((uint8_t *)w->hdr + RING_SCENE_OFFSET);
    memcpy((uint8_t *)w->hdr + RING_SCENE_DATA_OFFSET, w->scene, w->scene_len);
    /* pairs with the acquire load in ring_reader_scene: bytes complete before the length */
    ring_store_release32(slen, (uint32_t)w->scene_len);
}

int ring_writer_set_scene(ring_writer *w, const void *data, size_t len)
{
    if (!w || (!data && len) || len == 0)
        return -EINVAL;
    if (len > RING_SCENE_MAX)
        return -EMSGSIZE;
    if (w->scene)
        return -EBUSY;
    w->scene = xmalloc(len);
    memcpy(w->scene, data, len);
    w->scene_len = len;
    writer_put_scene(w); /* a shrunk segment: the next begin replaces it, scene included */
    return 0;
}
