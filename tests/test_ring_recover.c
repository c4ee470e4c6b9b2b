/* test_ring_recover: readers and the producer get out of any state someone with write
 * access can put the segment in, and a reader never returns a frame from a lapped slot.
 *
 *   forged    16 bytes written into a live segment: head = H and slot(H).seq = 2H+2 (H far
 *             ahead). The attached reader takes that "frame" and then, once the producer
 *             publishes its next real one (head moves back), gets that one: it does not wait
 *             for head to reach H. The same for ring_reader_wait.
 *   header    the header page scribbled on (the magic, then the state word set to closed):
 *             the producer notices at its next publish or heartbeat and puts a new segment
 *             (new epoch, cause RING_E_CORRUPT) in place; a fresh reader reads it, and one
 *             attached before the damage follows it.
 *   lapped    the state a reader meets when the producer laps it between its load of head
 *             and its load of the slot's seq: head = 3 while slot 3 holds frame 7. The reader
 *             must not return frame 7's bytes as frame 3 (it returns -EPROTO: head disagrees
 *             with its slot). Deterministic: the state is written, not raced for.
 *   overwritten  the slot overwritten by a later frame while the reader copies it: the
 *             reader's destination buffer is the slot's own header in our mapping, so the
 *             copy itself stores a later even seq there, exactly between the reader's first
 *             load of seq and its recheck. The recheck must refuse the copy, never return it
 *             (the reader then waits: -EAGAIN).
 */
#include "check.h"
#include "ring.h"
#include "ring_layout.h"
#include "ring_test_util.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>

#define MAXP 4096u
#define SLOTS 4u

static unsigned char buf[MAXP];

/* Our own read-write mapping of the segment under name (as anyone with write access may
 * make), or NULL. */
static uint8_t *map_segment(const char *name, size_t *size)
{
    char p[128];
    snprintf(p, sizeof p, "/dev/shm/blobcast.%s", name);
    int fd = open(p, O_RDWR);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) < 0)
        return NULL;
    void *m = mmap(NULL, (size_t)st.st_size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    *size = (size_t)st.st_size;
    return m == MAP_FAILED ? NULL : m;
}

static struct ring_shm_slot *slot_at(uint8_t *m, uint64_t seq)
{
    const struct ring_shm_header *h = (const struct ring_shm_header *)m;
    return (struct ring_shm_slot *)(m + RING_SLOTS_OFFSET + (seq % SLOTS) * h->id.slot_stride);
}

static int publish(ring_writer *w, uint64_t k, size_t len)
{
    tp_fill(buf, len, k, 7);
    uint64_t seq = 0;
    int rc = ring_writer_publish(w, buf, len, &seq);
    return rc ? rc : seq == k ? 0 : -1;
}

static ring_writer *make(const char *name)
{
    ring_writer *w = NULL;
    int rc = ring_writer_create(&w, name, &(ring_writer_opts){.slots = SLOTS, .max_payload = MAXP});
    CHECK(rc == 0, "create %s: %d (%s)", name, rc, ring_strerror(rc));
    return w;
}

static void test_forged(void)
{
    char name[64];
    snprintf(name, sizeof name, "recover-forged-%ld", (long)getpid());
    ring_writer *w = make(name);
    if (!w)
        return;
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    size_t len, size;
    uint64_t seq, skipped;
    for (uint64_t k = 0; k < 3; k++) {
        CHECK(publish(w, k, 100) == 0, "publish %llu", (unsigned long long)k);
        CHECK(ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 1000) == 0 && seq == k,
              "read %llu", (unsigned long long)k);
    }
    uint8_t *m = map_segment(name, &size);
    CHECK(m != NULL, "map the segment");
    if (!m)
        return;
    struct ring_shm_header *h = (struct ring_shm_header *)m;
    const uint64_t H = 1000000;
    for (int round = 0; round < 2; round++) {
        uint64_t forged = H + (uint64_t)round * 8;
        /* the 16 bytes: the slot's seq first, then head, as a producer would */
        ring_store_release64(&slot_at(m, forged)->sh_seq, 2 * forged + 2);
        ring_store_release64(&h->sh_head, forged);
        int rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 1000);
        CHECK(rc == 0 && seq == forged,
              "round %d: the reader takes the forged head: rc %d seq %llu", round, rc,
              (unsigned long long)seq);
        uint64_t k = 3 + (uint64_t)round;
        CHECK(publish(w, k, 100 + (size_t)round) == 0, "publish %llu", (unsigned long long)k);
        if (round == 1) {
            rc = ring_reader_wait(r, 1000);
            CHECK(rc == 0, "round 1: ring_reader_wait sees the real frame after a forged head: %d",
                  rc);
        }
        rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 1000);
        CHECK(rc == 0 && seq == k && len == 100 + (size_t)round && !tp_check(buf, len, seq),
              "round %d: the producer's next frame %llu reaches the attached reader: rc %d (%s) "
              "seq %llu",
              round, (unsigned long long)k, rc, ring_strerror(rc), (unsigned long long)seq);
    }
    munmap(m, size);
    ring_reader_destroy(r);
    ring_writer_destroy(w);
}

/* A fresh reader's first frame: 0 and its seq, or the error. */
static int fresh_read(const char *name, uint64_t *seq)
{
    ring_reader *r = NULL;
    int rc = ring_reader_open(&r, name);
    size_t len = 0;
    if (!rc)
        rc = ring_reader_next(r, buf, sizeof buf, &len, seq, NULL, 0);
    if (!rc && tp_check(buf, len, *seq))
        rc = -1000;
    ring_reader_destroy(r);
    return rc;
}

static void test_header(void)
{
    char name[64];
    snprintf(name, sizeof name, "recover-header-%ld", (long)getpid());
    ring_writer *w = make(name);
    if (!w)
        return;
    CHECK(publish(w, 0, 100) == 0, "publish 0");
    ring_reader *r = NULL;
    size_t len, size;
    uint64_t seq = 0;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    CHECK(ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 1000) == 0, "read 0");
    uint64_t e0 = ring_writer_epoch(w);

    uint8_t *m = map_segment(name, &size);
    CHECK(m != NULL, "map the segment");
    if (!m)
        return;
    m[0] ^= 0x20; /* the magic */
    int rc = fresh_read(name, &seq);
    CHECK(rc == -EPROTO, "a fresh reader refuses the damaged header: %d", rc);
    munmap(m, size);
    CHECK(publish(w, 0, 120) == 0, "the next publish goes into a new segment as frame 0");
    CHECK(ring_writer_recoveries(w) == 1 && ring_writer_recovery_cause(w) == RING_E_CORRUPT &&
              ring_writer_epoch(w) != e0,
          "the producer replaced the damaged segment: %llu recoveries, cause %d",
          (unsigned long long)ring_writer_recoveries(w), ring_writer_recovery_cause(w));
    rc = fresh_read(name, &seq);
    CHECK(rc == 0 && seq == 0, "a fresh reader reads the new segment: %d (%s)", rc,
          ring_strerror(rc));
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 1000);
    CHECK(rc == 0 && len == 120 && ring_reader_epoch(r) == ring_writer_epoch(w),
          "the attached reader followed it: %d", rc);

    /* the state word set to "closed" by someone else: a heartbeat is enough to notice */
    m = map_segment(name, &size);
    CHECK(m != NULL, "map the new segment");
    if (!m)
        return;
    ring_store_release32(&((struct ring_shm_header *)m)->sh_state, RING_SHM_CLOSED);
    munmap(m, size);
    ring_writer_heartbeat(w);
    CHECK(ring_writer_recoveries(w) == 2, "a heartbeat noticed the forged state word: %llu",
          (unsigned long long)ring_writer_recoveries(w));
    ring_info in;
    rc = ring_info_get(name, &in);
    CHECK(rc == 0 && in.state == RING_LIVE, "info: live again (rc %d, state %d)", rc,
          rc ? -1 : (int)in.state);
    ring_reader_destroy(r);
    ring_writer_destroy(w);
}

static void test_lapped(void)
{
    char name[64];
    snprintf(name, sizeof name, "recover-lapped-%ld", (long)getpid());
    ring_writer *w = make(name);
    if (!w)
        return;
    for (uint64_t k = 0; k < 2 * SLOTS; k++)
        CHECK(publish(w, k, 100 + (size_t)k) == 0, "publish %llu", (unsigned long long)k);
    size_t size;
    uint8_t *m = map_segment(name, &size);
    CHECK(m != NULL, "map the segment");
    if (!m)
        return;
    struct ring_shm_header *h = (struct ring_shm_header *)m;
    /* head back to 3, whose slot now holds frame 7 (seq 2*7+2 = 16, not 2*3+2 = 8) */
    ring_store_release64(&h->sh_head, SLOTS - 1);
    CHECK(ring_load_acquire64(&slot_at(m, SLOTS - 1)->sh_seq) == 2 * (2 * SLOTS - 1) + 2,
          "slot 3 holds frame 7");
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    size_t len = 0;
    uint64_t seq = 0;
    int rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 0);
    const char *why = rc == 0 ? tp_check(buf, len, seq) : NULL;
    CHECK(rc == -EPROTO, "a head whose slot was lapped: expected -EPROTO, got %d (%s)%s%s", rc,
          ring_strerror(rc), why ? ": returned a frame that is not the one it says: " : "",
          why ? why : "");
    munmap(m, size);
    ring_reader_destroy(r);
    ring_writer_destroy(w);
}

static void test_overwritten(void)
{
    char name[64];
    snprintf(name, sizeof name, "recover-over-%ld", (long)getpid());
    ring_writer *w = make(name);
    if (!w)
        return;
    /* frame 3: 64 bytes whose first 8 are the seq of frame 7 done, 2*7+2 */
    uint64_t later = 2 * (2 * SLOTS - 1) + 2;
    unsigned char pay[64];
    memset(pay, 0x11, sizeof pay);
    memcpy(pay, &later, sizeof later);
    for (uint64_t k = 0; k < SLOTS; k++)
        CHECK(ring_writer_publish(w, pay, sizeof pay, NULL) == 0, "publish %llu",
              (unsigned long long)k);
    size_t size;
    uint8_t *m = map_segment(name, &size);
    CHECK(m != NULL, "map the segment");
    if (!m)
        return;
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    struct ring_shm_slot *sl = slot_at(m, SLOTS - 1);
    size_t len = 0;
    uint64_t seq = 0;
    /* the copy of frame 3 lands on slot 3's header [0, 64), its source is [64, 128) */
    int rc = ring_reader_next(r, sl, sizeof *sl, &len, &seq, NULL, 0);
    CHECK(rc == -EAGAIN || rc == -EPROTO,
          "a slot overwritten during the copy: expected no frame (-EAGAIN, -EPROTO), got %d "
          "(%s)%s",
          rc, ring_strerror(rc), rc == 0 ? ": the torn copy was returned" : "");
    munmap(m, size);
    ring_reader_destroy(r);
    ring_writer_destroy(w);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_recover\nReaders and producer recover from forged segment "
             "states; lapped slots are never returned (see the source).");
        return 0;
    }
    test_forged();
    test_header();
    test_lapped();
    test_overwritten();
    return test_finish("test_ring_recover");
}
