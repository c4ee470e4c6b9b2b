/* ring.h: a named POSIX shared-memory ring of frames, one producer, any number of readers.
 *
 * Overwrite-oldest; the producer never waits for a reader, a reader that falls behind skips
 * to the newest frame. Segments are named "/blobcast.NAME" (NAME matches
 * [A-Za-z0-9._-]{1,64}). The protocol (seqlock per slot, futex wake-ups, liveness through
 * an OS-held lock, epoch change on producer restart) is described in ring.c.
 *
 * Payloads are opaque bytes to the ring; blobcast puts frame wire forms in them (frame.h).
 *
 * Errors: functions return 0 or a negative code from RING_ERRORS below. The ring's own
 * conditions that have a fitting errno keep it (-EPROTO for a segment that fails
 * validation, and so on); those that have none get codes of their own (-3001...); any other
 * negative value is a system error, -errno (-EACCES: the segment's mode denies us).
 * ring_strerror() turns any of them into text. Nothing here prints or exits.
 *
 * Threads: a ring_writer or ring_reader is used by one thread at a time.
 */
#ifndef BLOBCAST_RING_H
#define BLOBCAST_RING_H

#include "bc_error.h"

#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#define RING_ABI_MAJOR 1
#define RING_ABI_MINOR 1 /* 1: the scene record (ring_writer_set_scene) */
#define RING_NAME_MAX 64

/* The ring's error table: X(name, value, message). */
#define RING_ERRORS(X)                                                                             \
    X(RING_OK, 0, "ok")                                                                            \
    X(RING_E_INVAL, -EINVAL, "invalid ring name or argument")                                      \
    X(RING_E_EXIST, -EEXIST, "a live producer already holds this ring name")                       \
    X(RING_E_NOENT, -ENOENT, "no such ring segment")                                               \
    X(RING_E_CORRUPT, -EPROTO, "ring segment fails validation (corrupt or foreign)")               \
    X(RING_E_MSGSIZE, -EMSGSIZE, "payload larger than the ring's slots")                           \
    X(RING_E_NOBUFS, -ENOBUFS, "reader buffer too small for the frame")                            \
    X(RING_E_AGAIN, -EAGAIN, "no new frame yet")                                                   \
    X(RING_E_OWNER, -3001, "ring segment is owned by another user")                                \
    X(RING_E_MODE, -3002, "ring segment may be written by other users (mode too wide)")            \
    X(RING_E_SHRUNK, -3003, "ring segment was truncated (shrunk) by another process")              \
    X(RING_E_FRAME_LOST, -3004, "ring segment was truncated during this frame; it was dropped")    \
    X(RING_E_NOTSEG, -3005,                                                                        \
      "the ring name is held by something that is not a ring segment "                             \
      "(a directory or a link)")                                                                   \
    X(RING_E_CLAIM, -3006,                                                                         \
      "another user's file /dev/shm/.blobcast-claim.NAME blocks replacing "                        \
      "this ring")

enum ring_error { RING_ERRORS(BC_ERROR_ENUM) };

/* The widest mode a producer may give a segment and a reader accepts by default: owner and
 * group read and write, others at most read. Anyone who may write a segment can forge its
 * frames (or shrink it), so writing by the world is never allowed. */
#define RING_MODE_MAX 0664

typedef struct ring_writer ring_writer;
typedef struct ring_reader ring_reader;

/* 1 when name matches [A-Za-z0-9._-]{1,64}, else 0. */
int ring_name_valid(const char *name);

/* The name "default" is each user's own ring: the programs take it as "default-UID" (the
 * caller's real uid), so two users' simulators and viewers started without a name do not
 * meet in one shared /dev/shm name, where the second would be refused (a live producer
 * holds it, or the segment is another user's). A user who wants another's default ring
 * names it in full ("default-1000", with --allow-owner). Returns buf holding that name
 * for "default" (cap at least RING_NAME_MAX + 1), else name itself. */
#define RING_NAME_DEFAULT "default"
const char *ring_name_resolve(const char *name, char *buf, size_t cap);
const char *ring_strerror(int err);

typedef struct ring_writer_opts {
    uint32_t slots;     /* power of two >= 4; 0 = default (8) */
    size_t max_payload; /* bytes per slot; 0 = default (enough for 100 k nodes with attr) */
    mode_t mode;        /* 0 = 0600; must include 0600 and stay within RING_MODE_MAX */
} ring_writer_opts;

/* Creates the segment for name and becomes its producer. The segment is built under a
 * private name and put in place complete, so readers never see it half made. The mode is
 * applied with fchmod (the umask does not narrow it). Producer liveness is an OFD lock on
 * the segment's open file: a child forked without exec shares it and keeps the ring LIVE
 * until it exits too. A segment left by a dead producer
 * is replaced (readers notice the new epoch and reattach); a live producer's is -EEXIST. A
 * dead segment this user may not replace is -EACCES or -EPERM (ring_name_owner says whose).
 *
 * Shrinking: if another process truncates the segment, the producer does not die (SIGBUS is
 * caught, ring_guard.c); the next begin, publish or heartbeat puts a new segment with a new
 * epoch in its place (readers reattach) and ring_writer_recoveries() counts it. A frame
 * being written into the shrunk segment through begin/commit is lost: commit returns
 * RING_E_FRAME_LOST; publish writes it again into the new segment and returns 0. */
int ring_writer_create(ring_writer **out, const char *name, const ring_writer_opts *opts);
/* Publishes len bytes as the next frame; returns 0 and stores its sequence number (from 0). */
int ring_writer_publish(ring_writer *w, const void *data, size_t len, uint64_t *seq);
/* Zero-copy publish: begin returns a pointer to max_payload writable bytes in the next slot,
 * valid until commit; commit publishes the first len of them. */
int ring_writer_begin(ring_writer *w, void **payload, size_t *cap);
int ring_writer_commit(ring_writer *w, size_t len, uint64_t *seq);
size_t ring_writer_max_payload(const ring_writer *w);
/* How many times the segment was found truncated, or its header page damaged (by anyone
 * with write access), and replaced (see above); and why the last time: RING_E_SHRUNK or
 * RING_E_CORRUPT (0 before the first). Checked at every begin, publish and heartbeat. */
uint64_t ring_writer_recoveries(const ring_writer *w);
int ring_writer_recovery_cause(const ring_writer *w);
/* The epoch of the writer's current segment. */
uint64_t ring_writer_epoch(const ring_writer *w);
/* Owner and mode of whatever file holds the ring name now: 0, or -ENOENT / -EINVAL. For
 * messages ("a dead segment owned by uid N holds the name"). */
int ring_name_owner(const char *name, uid_t *uid, mode_t *mode);
/* Refreshes the heartbeat ring_info_get reports, for a producer with nothing to publish for a
 * while (every publish beats too). Liveness does not depend on it. NULL is a no-op. */
void ring_writer_heartbeat(ring_writer *w);
/* Publishes the producer's static scene (opaque bytes; blobcast puts a geom.h record there),
 * at most RING_SCENE_BYTES, once per producer run: readers attached now or later see it with
 * ring_reader_scene. -EMSGSIZE too long, -EBUSY already set, -EINVAL bad arguments. */
#define RING_SCENE_BYTES 1984
int ring_writer_set_scene(ring_writer *w, const void *data, size_t len);
/* Marks the ring cleanly closed, wakes readers, unmaps and unlinks. NULL is a no-op. */
void ring_writer_destroy(ring_writer *w);

/* What a reader sees of its producer. The state describes the segment the reader holds:
 *
 *   ABSENT --(a valid segment appears under the name)--> LIVE
 *   LIVE   --(the producer's lock is gone, no clean close)--> DEAD     (noticed within ~50 ms
 *                                                                       while waiting)
 *   LIVE   --(ring_writer_destroy)--> CLOSED                          (at once: it wakes readers)
 *   DEAD or CLOSED --(a new producer takes the name: new epoch)--> LIVE (reattached by itself;
 *                                                                       sequence numbers
 *                                                                       restart at 0)
 *   any    --(the segment under the name fails validation)--> ABSENT, and calls return -EPROTO
 *
 * A reader keeps the segment it holds after the producer died or closed (and the name went
 * away), so the state stays DEAD or CLOSED rather than going back to ABSENT, and the newest
 * complete frame stays readable (a reader that opens on a dead ring gets it once). */
typedef enum ring_state {
    RING_ABSENT = 0, /* no segment yet (or it went away): waiting for a producer */
    RING_LIVE = 1,   /* a producer holds the ring */
    RING_DEAD = 2,   /* the producer died (its lock is gone) without closing */
    RING_CLOSED = 3, /* the producer closed the ring cleanly */
} ring_state;

/* Which segments a reader trusts. By default only one owned by this process's effective uid
 * or by root, with a mode within RING_MODE_MAX: otherwise another user could take the name
 * first, or write into the segment, and serve forged frames. */
typedef struct ring_reader_opts {
    int allow_owner; /* 1: accept any owner and any mode (--allow-owner) */
} ring_reader_opts;

/* Opens a reader on name. Succeeds whether or not a producer exists yet; the reader attaches
 * when one appears and reattaches by itself when a new producer takes the name. opts NULL
 * means the defaults. */
int ring_reader_open(ring_reader **out, const char *name);
int ring_reader_open_opts(ring_reader **out, const char *name, const ring_reader_opts *opts);
/* Waits up to timeout_ms (0 = poll, < 0 = forever) for a frame newer than the last one this
 * reader returned, copies it into buf and returns 0 with its length and sequence number.
 * If the reader fell behind, it returns the newest frame and *skipped says how many it
 * missed. Returns -EAGAIN on timeout (check ring_reader_state for why), -ENOBUFS when cap is
 * too small (*len then holds the size needed), -EPROTO for a segment whose header is bad.
 * The copy is consistent (never torn) but its content is the producer's: validate it.
 *
 * Which frame: the newest one there, if its sequence number is at least the next one this
 * reader wants (the last returned + 1; after attaching to a producer run, the newest frame
 * at attach time counts as new, so a reader that attaches gets a picture at once).
 * *skipped = returned seq - wanted seq: frames of this run published after the reader
 * attached that it never got (0 when it keeps up). Frames that were already there when it
 * attached are not counted. Any of len, seq, skipped may be NULL.
 * Returns: 0 a frame; -EAGAIN nothing new within timeout_ms (ring_reader_state says whether
 * the producer is LIVE, DEAD, CLOSED or ABSENT); -ENOBUFS buf too small (*len = needed; the
 * frame is not consumed); -EPROTO the segment header (reader detached, state ABSENT) or the
 * newest frame's length (reader stays attached) is corrupt; -EINVAL bad arguments.
 * Refusals, returned at once (the reader holds nothing; the name is looked at again on the
 * next call): -EACCES (the segment's mode denies this user), RING_E_OWNER and RING_E_MODE
 * (ring_reader_opts; ring_reader_owner says who and what mode). RING_E_SHRUNK: the segment
 * held was truncated by someone; the copy was thrown away, the reader let go of it and
 * reattaches on the next call.
 * A segment that fails validation is not a reason to spin: the reader keeps looking at the
 * name in 50 ms ticks until timeout_ms has passed and then returns -EPROTO (at once with
 * timeout 0). A head counter that disagrees with its slot makes the whole segment suspect:
 * -EPROTO, the reader lets go of it (ABSENT) and attaches again on the next call.
 * Waiting sleeps on a futex in ticks of at most 50 ms and checks liveness between ticks;
 * a reader that can only read the segment (its mode denies writing) sleeps 5 ms ticks. */
int ring_reader_next(ring_reader *r, void *buf, size_t cap, size_t *len, uint64_t *seq,
                     uint64_t *skipped, int timeout_ms);
/* Waits like ring_reader_next for a frame newer than the last one returned, without copying
 * it: 0 when one is there (the next ring_reader_next with timeout 0 gets it or a newer one),
 * -EAGAIN on timeout, -EPROTO for a bad segment. For event loops and benchmarks. */
int ring_reader_wait(ring_reader *r, int timeout_ms);
/* The producer's state as last observed (updated by ring_reader_next and ring_reader_poll). */
ring_state ring_reader_state(const ring_reader *r);
/* Refreshes the state without waiting for a frame (reattaches if a new producer appeared). */
ring_state ring_reader_poll(ring_reader *r);
/* The epoch of the producer run the reader is attached to (0 if none). */
uint64_t ring_reader_epoch(const ring_reader *r);
/* The pid its producer recorded (0 if none; for messages only: pids are reused). */
int32_t ring_reader_producer_pid(const ring_reader *r);
/* Copies the scene bytes of the producer run the reader is attached to into buf (cap bytes)
 * and stores their length in *len: 0 when the producer published none (yet), or its segment
 * predates ABI minor 1. -ENOBUFS cap too small (*len = needed), -EPROTO a length beyond
 * RING_SCENE_BYTES, -ENOENT not attached. The copy is the producer's: validate it. */
int ring_reader_scene(const ring_reader *r, void *buf, size_t cap, size_t *len);
/* Largest payload the current segment can carry (0 if none attached). */
size_t ring_reader_max_payload(const ring_reader *r);
/* How many copies this reader threw away because the producer overwrote the slot while it
 * copied (or had just done so): the seqlock at work. For tests and statistics. */
uint64_t ring_reader_retries(const ring_reader *r);
/* Owner and mode of the segment last found under the name (held or refused): 0, or -ENOENT
 * when none was seen yet. */
int ring_reader_owner(const ring_reader *r, uid_t *uid, mode_t *mode);
/* Nanoseconds since the producer of the held segment last published or beat (0 when none
 * is held). A LIVE producer whose heartbeat is older than RING_STALL_NS is stalled (stopped
 * by SIGSTOP, or hung): its lock is held but nothing comes. */
uint64_t ring_reader_heartbeat_age(const ring_reader *r);
#define RING_STALL_NS 2000000000ull
/* 1 when the held producer is LIVE but stalled: its heartbeat is older than RING_STALL_NS
 * and its process is stopped (SIGSTOP) or spent no CPU time over the last 250 ms or more
 * (hung). A producer that is merely slow (a long step, still computing) is not stalled. The
 * process is looked at through /proc (same pid namespace, started before the segment);
 * where it cannot be seen, the heartbeat alone decides. Call it from the reading loop. */
int ring_reader_stalled(ring_reader *r);
void ring_reader_destroy(ring_reader *r);

/* A snapshot of a ring for `blobcast-ring info` and `ls`. */
typedef struct ring_info {
    char name[RING_NAME_MAX + 1];
    ring_state state;
    uint32_t abi_major, abi_minor;
    uint64_t epoch;
    int32_t producer_pid;
    uint64_t producer_start_ns; /* CLOCK_REALTIME at creation */
    uint64_t frames_published;  /* head + 1, or 0 */
    uint64_t heartbeat_age_ns;  /* since the producer's last heartbeat */
    int stalled;                /* LIVE, old heartbeat, process stopped or idle (see reader) */
    uint32_t slots;
    size_t max_payload;
    size_t last_frame_size;
    size_t segment_size;
    uid_t owner_uid; /* of the segment file */
    mode_t mode;     /* its permission bits */
} ring_info;

/* Fills *out for the segment under name. RING_E_OWNER / RING_E_MODE under the default policy
 * (opts NULL) as for readers; then only out->name, owner_uid and mode are filled. */
int ring_info_get(const char *name, ring_info *out);
int ring_info_get_opts(const char *name, ring_info *out, const ring_reader_opts *opts);
/* Calls fn for every ring segment present (by name); stops early when fn returns non-zero. */
int ring_list(int (*fn)(const char *name, void *ctx), void *ctx);

#endif
