/* ring_layout.h: the bytes of a ring segment, and the segment helpers ring.c builds on.
 *
 * Private to the ring (ring.c, ring_reader.c, ring_shm.c) and to its tests, which scribble on these
 * offsets. Applications use ring.h only.
 *
 *   offset            size           what
 *   0                 4096           struct ring_shm_header (producer-written page); from
 *                                    ABI minor 1, bytes 2048.. hold the scene record:
 *                                    RING_SCENE_OFFSET u32 length (0 = none yet), its data
 *                                    from RING_SCENE_DATA_OFFSET
 *   4096              4096           struct ring_shm_readers (the futex word: readers write it)
 *   8192 + i*stride   stride         slot i: struct ring_shm_slot, then max_payload bytes
 *
 * Everything is host byte order; byte_order holds RING_BYTE_ORDER so that a reader on
 * another order (say, a dump of the segment moved elsewhere) refuses it. Fields that change
 * while the ring runs are ring_au32/ring_au64 with the sh_ prefix and are only touched
 * through ring_atomic.h. The ring_shm_ident block is written once, before sh_abi is
 * published with a release store; readers copy it out and validate the copy.
 */
#ifndef BLOBCAST_RING_LAYOUT_H
#define BLOBCAST_RING_LAYOUT_H

#include "bc_assert.h"
#include "ring.h"
#include "ring_atomic.h"

#include <stdalign.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#define RING_MAGIC 0x474e4952424f4c42ull /* "BLOBRING" read as a little-endian u64 */
#define RING_BYTE_ORDER 0x01020304u
#define RING_PAGE 4096u
#define RING_READERS_OFFSET 4096u
#define RING_SLOTS_OFFSET 8192u
#define RING_CACHE_LINE 64u
#define RING_HEAD_NONE UINT64_MAX /* sh_head before the first frame */
#define RING_SLOTS_MIN 2u         /* readers accept >= 2; the writer asks for >= 4 */
#define RING_SLOTS_MAX (1u << 16)
#define RING_PAYLOAD_LIMIT (1ull << 30) /* 1 GiB per slot: anything larger is corrupt */
#define RING_SCENE_OFFSET 2048u         /* ring_au32: scene bytes, published last (release) */
#define RING_SCENE_DATA_OFFSET 2112u    /* the scene bytes, written once before their length */
#define RING_SCENE_MAX (RING_PAGE - RING_SCENE_DATA_OFFSET) /* 1984 bytes */
#define RING_SHM_DIR "/dev/shm" /* where Linux shm_open puts its names */
#define RING_SHM_PREFIX "blobcast."

/* sh_state values. */
enum { RING_SHM_RUNNING = 1, RING_SHM_CLOSED = 2 };

/* Identity and geometry: written once by the producer, before sh_abi. 72 bytes. */
struct ring_shm_ident {
    uint64_t magic;            /* RING_MAGIC */
    uint32_t byte_order;       /* RING_BYTE_ORDER */
    uint32_t header_size;      /* sizeof(struct ring_shm_header) */
    uint32_t slot_header_size; /* sizeof(struct ring_shm_slot); payload starts there */
    uint32_t slots;            /* power of two */
    uint64_t slot_stride;      /* bytes from one slot to the next, multiple of 64 */
    uint64_t max_payload;      /* payload bytes a slot holds */
    uint64_t total_size;       /* RING_SLOTS_OFFSET + slots * slot_stride = file size */
    uint64_t epoch;            /* random, non-zero, per producer run */
    uint64_t start_ns;         /* CLOCK_REALTIME at creation */
    int32_t producer_pid;
    uint32_t reserved;
};

/* Page 0. Written by the producer only. 320 bytes. */
struct ring_shm_header {
    struct ring_shm_ident id;              /* offset 0 */
    ring_au32 sh_abi;                      /* 72: major << 16 | minor, published last */
    alignas(64) ring_au64 sh_head;         /* 128: seq of the newest complete frame */
    alignas(64) ring_au64 sh_heartbeat_ns; /* 192: CLOCK_MONOTONIC of the last publish/beat */
    alignas(64) ring_au32 sh_state;        /* 256: RING_SHM_RUNNING or RING_SHM_CLOSED */
};

/* Page 1, the readers' page: the futex word, on its own page because readers write it
 * (they map everything else read-only). Bit 0 is "someone sleeps on this word", set by a
 * reader before FUTEX_WAIT; bits 1-31 change with every publish. The producer replaces the
 * whole word after each frame (exchange, never a wait) and makes the FUTEX_WAKE call only
 * when the old value had bit 0 set. */
#define RING_FUTEX_SLEEPER 1u
struct ring_shm_readers {
    alignas(64) ring_au32 sh_futex;
};

/* Head of every slot. 64 bytes; the payload follows. */
struct ring_shm_slot {
    ring_au64 sh_seq; /* 0 never written, 2k+1 writing frame k, 2k+2 frame k complete */
    ring_au64 sh_len; /* payload bytes of frame k; valid while sh_seq == 2k+2 */
    uint8_t reserved[48];
};

_Static_assert(sizeof(struct ring_shm_ident) == 72, "ident is 72 bytes");
_Static_assert(offsetof(struct ring_shm_header, sh_abi) == 72, "abi at 72");
_Static_assert(offsetof(struct ring_shm_header, sh_head) == 128, "head on its own line");
_Static_assert(offsetof(struct ring_shm_header, sh_heartbeat_ns) == 192, "heartbeat line");
_Static_assert(offsetof(struct ring_shm_header, sh_state) == 256, "state on its own line");
_Static_assert(sizeof(struct ring_shm_header) <= RING_PAGE, "header fits its page");
_Static_assert(sizeof(struct ring_shm_header) <= RING_SCENE_OFFSET, "scene area after header");
_Static_assert(sizeof(struct ring_shm_slot) == 64, "slot header is one line");

#define RING_ABI_WORD ((uint32_t)RING_ABI_MAJOR << 16 | (uint32_t)RING_ABI_MINOR)

/* The validated copy of a segment's ident, and the numbers derived from it. */
typedef struct ring_geom {
    uint32_t abi_major, abi_minor;
    uint32_t slots, mask;
    uint32_t slot_header_size;
    uint64_t stride, max_payload, total_size, epoch, start_ns;
    int32_t pid;
} ring_geom;

/* A mapped segment, as a reader (or ring_info_get) holds it. */
typedef struct ring_segment {
    int fd;              /* -1 when none */
    const uint8_t *base; /* read-only mapping of total_size bytes */
    size_t map_size;
    struct ring_shm_readers *readers;          /* read-write mapping of page 1, or NULL */
    const struct ring_shm_readers *readers_ro; /* page 1 inside base */
    ring_geom g;
    dev_t dev;
    ino_t ino;
    int guard, guard_rw; /* ring_guard slots of base and readers, -1 when none */
} ring_segment;

/* Which segments a reader accepts (ring.h: ring_reader_opts). st_uid and st_mode of the
 * segment are checked right after fstat, before anything is mapped. */
typedef struct ring_policy {
    int allow_owner; /* accept any owner and any mode */
} ring_policy;

/* Writes RING_SHM_DIR "/" RING_SHM_PREFIX name into buf. -EINVAL for a bad name. */
int ring_shm_path(char *buf, size_t cap, const char *name);
/* Checks a copied ident against the ABI word and the file size; fills g. -EPROTO if bad. */
int ring_shm_validate(const struct ring_shm_ident *id, uint32_t abi, uint64_t file_size,
                      ring_geom *g);
/* Opens, maps and validates the segment that name points to now. -ENOENT, -EPROTO, -EACCES,
 * RING_E_OWNER, RING_E_MODE (the segment's uid and mode are then in *uid, *mode) ... */
int ring_shm_attach(ring_segment *s, const char *name, const ring_policy *pol, uid_t *uid,
                    mode_t *mode);
void ring_shm_detach(ring_segment *s);
/* 1 when a page of the segment's mappings faulted (it was truncated): see ring_guard.c. */
int ring_shm_lost(const ring_segment *s);
/* 1 when some process holds the producer lock on fd, 0 when none does, or -errno. */
int ring_shm_lock_held(int fd);
/* 1 when name still names the file (dev, ino), 0 when it names another or none, -errno. */
int ring_shm_same_file(const char *name, dev_t dev, ino_t ino);

/* The producer's side: a fresh segment, created, initialised, locked and in place. */
typedef struct ring_shm_created {
    int fd;
    uint8_t *base;
    size_t size;
    dev_t dev;
    ino_t ino;
    int guard; /* ring_guard slot of base */
} ring_shm_created;
int ring_shm_create(ring_shm_created *c, const char *name, const struct ring_shm_ident *id,
                    mode_t mode);

static inline const struct ring_shm_header *ring_seg_header(const ring_segment *s)
{
    return (const struct ring_shm_header *)s->base;
}

static inline const struct ring_shm_slot *ring_seg_slot(const ring_segment *s, uint64_t seq)
{
    /* the validated geometry keeps every slot inside the mapping */
    BC_ASSERT(RING_SLOTS_OFFSET + ((seq & s->g.mask) + 1) * s->g.stride <= s->map_size);
    return (const struct ring_shm_slot *)(s->base + RING_SLOTS_OFFSET +
                                          (size_t)(seq & s->g.mask) * s->g.stride);
}

uint64_t ring_now_mono_ns(void);

/* The futex call on a segment's word (ring.c's "Waiting"): the producer's FUTEX_WAKE after a
 * frame (ring.c), a sleeping reader's FUTEX_WAIT (ring_reader.c). */
static inline long ring_futex(ring_au32 *word, int op, uint32_t val, const struct timespec *ts)
{
    return syscall(SYS_futex, (uint32_t *)word, op, val, ts, NULL, 0);
}

/* What /proc says of the producer process pid of a segment made at start_ns (CLOCK_REALTIME):
 * its CPU time so far (user + system, in clock ticks) and its state letter ('R', 'S', 'T'
 * stopped...). -ESRCH when there is no such process that could be the producer (none, or one
 * started after the segment was made: another pid namespace, or the pid reused), -errno when
 * /proc cannot be read. */
int ring_proc_sample(int32_t pid, uint64_t start_ns, uint64_t *cpu_ticks, char *state);
/* The stall verdict for a producer whose heartbeat is older than RING_STALL_NS, from two
 * samples of its process taken apart: 1 stalled (stopped, or no CPU time spent between the
 * samples, or not to be seen, when the heartbeat alone decides), 0 working slowly. */
int ring_proc_stalled(int have_prev, uint64_t prev_ticks, int rc, uint64_t ticks, char state);

/* ring_guard.c: SIGBUS from a segment shrunk under its mappings becomes a flag. add
 * registers [p, p + len) and returns its slot (or -ENOSPC: then a fault there kills, as
 * before); lost says whether a fault hit the range since it was added (the faulting pages
 * now read as zeros); remove before munmap. */
int ring_guard_add(const void *p, size_t len);
int ring_guard_lost(int slot);
void ring_guard_remove(int slot);

#endif
