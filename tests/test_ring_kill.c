/* test_ring_kill: SIGKILL the producer in the middle of writing, ten times over.
 *
 * Each round a child process becomes the producer of the same name (replacing the dead
 * segment of the round before), and publishes large self-checking frames with the zero-copy
 * begin/commit pair as fast as it can, so the kill lands mid-write almost always. The
 * reader, opened before the first producer ever existed, must: accept only intact frames;
 * report RING_DEAD within 1 s of the kill (measured here); still offer the last complete
 * frame to a reader that opens after the death; and pick up the next producer (a new epoch)
 * by itself. The last producer closes cleanly and the reader must see RING_CLOSED. */
#include "check.h"
#include "ring.h"
#include "ring_layout.h"
#include "ring_test_util.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>

#define ROUNDS 10
#define MAX_PAYLOAD (1u << 20)

struct shared {
    atomic_int create_rc;
    atomic_int created;
};

static void producer_main(const char *name, struct shared *sh, uint64_t salt, int clean)
{
    ring_writer *w = NULL;
    int rc =
        ring_writer_create(&w, name, &(ring_writer_opts){.slots = 4, .max_payload = MAX_PAYLOAD});
    atomic_store(&sh->create_rc, rc);
    atomic_store(&sh->created, 1);
    if (rc)
        _exit(3);
    uint64_t x = salt;
    for (uint64_t k = 0; !clean || k < 20; k++) {
        x = tp_mix(x + k);
        size_t len = MAX_PAYLOAD / 2 + (size_t)(x % (MAX_PAYLOAD / 2));
        void *p;
        size_t cap;
        ring_writer_begin(w, &p, &cap);
        tp_fill(p, len, k, salt);
        ring_writer_commit(w, len, NULL);
        if (clean)
            tp_sleep_ms(5);
    }
    ring_writer_destroy(w);
    _exit(0);
}

static pid_t start_producer(const char *name, struct shared *sh, uint64_t salt, int clean)
{
    atomic_store(&sh->created, 0);
    pid_t pid = fork();
    if (pid == 0)
        producer_main(name, sh, salt, clean);
    while (!atomic_load(&sh->created))
        tp_sleep_ms(1);
    return pid;
}

/* 1 when the dead producer left the slot after head half-written (odd sequence number). */
static int killed_mid_write(const char *name)
{
    char path[128];
    snprintf(path, sizeof path, "/dev/shm/blobcast.%s", name);
    int fd = open(path, O_RDONLY);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) < 0) {
        if (fd >= 0)
            close(fd);
        return 0;
    }
    const uint8_t *b = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_SHARED, fd, 0);
    close(fd);
    if (b == MAP_FAILED)
        return 0;
    const struct ring_shm_header *h = (const void *)b;
    uint64_t next = ring_load_acquire64(&h->sh_head) + 1;
    const struct ring_shm_slot *s =
        (const void *)(b + RING_SLOTS_OFFSET + (next & (h->id.slots - 1)) * h->id.slot_stride);
    int odd = ring_load_acquire64(&s->sh_seq) == 2 * next + 1;
    munmap((void *)b, (size_t)st.st_size);
    return odd;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_kill\nSIGKILL the producer mid-write 10 times; readers survive.");
        return 0;
    }
    char name[64];
    snprintf(name, sizeof name, "kill-%ld", (long)getpid());
    struct shared *sh = tp_shared(sizeof *sh);
    uint8_t *buf = malloc(MAX_PAYLOAD), *last = malloc(MAX_PAYLOAD);
    size_t last_len = 0;
    uint64_t last_seq = 0;

    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0 && ring_reader_state(r) == RING_ABSENT,
          "reader opens before any producer, ABSENT");
    uint64_t detect_ns[ROUNDS] = {0}, bad = 0, prev_epoch = 0, salt = tp_mix((uint64_t)getpid());
    int rounds_ok = 0, mid_write = 0;
    for (int round = 0; round < ROUNDS; round++) {
        pid_t pid = start_producer(name, sh, salt + (uint64_t)round, 0);
        CHECK(atomic_load(&sh->create_rc) == 0, "round %d: producer create over the dead ring: %d",
              round, atomic_load(&sh->create_rc));
        /* Wait for three intact frames of this run. */
        int frames = 0;
        uint64_t t0 = tp_now_ns();
        while (frames < 3 && tp_now_ns() - t0 < 10000000000ull) {
            size_t len;
            uint64_t seq, skipped;
            int rc = ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, 100);
            if (rc != 0)
                continue;
            if (tp_check(buf, len, seq)) {
                bad++;
                continue;
            }
            if (ring_reader_epoch(r) != prev_epoch) {
                frames++;
                memcpy(last, buf, len);
                last_len = len;
                last_seq = seq;
            }
        }
        uint64_t epoch = ring_reader_epoch(r);
        CHECK(frames == 3, "round %d: expected 3 frames of the new run, got %d", round, frames);
        CHECK(epoch != 0 && epoch != prev_epoch,
              "round %d: expected a new epoch (old %llx, now %llx)", round,
              (unsigned long long)prev_epoch, (unsigned long long)epoch);
        CHECK(ring_reader_state(r) == RING_LIVE, "round %d: LIVE while producing", round);

        kill(pid, SIGKILL);
        uint64_t tk = tp_now_ns();
        ring_state st = RING_LIVE;
        while (st != RING_DEAD && tp_now_ns() - tk < 5000000000ull) {
            size_t len;
            uint64_t seq, skipped;
            int rc = ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, 50);
            if (rc == 0) {
                if (tp_check(buf, len, seq)) {
                    bad++;
                } else {
                    memcpy(last, buf, len);
                    last_len = len;
                    last_seq = seq;
                }
            }
            st = ring_reader_state(r);
        }
        detect_ns[round] = tp_now_ns() - tk;
        waitpid(pid, NULL, 0);
        mid_write += killed_mid_write(name);
        CHECK(st == RING_DEAD, "round %d: expected RING_DEAD after SIGKILL, state %d", round, st);
        CHECK(detect_ns[round] < 1000000000ull, "round %d: death noticed after %.3f s (limit 1 s)",
              round, (double)detect_ns[round] / 1e9);
        /* Anything still to read is intact, and the last good frame stays readable. */
        size_t len;
        uint64_t seq, skipped;
        while (ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, 0) == 0) {
            if (tp_check(buf, len, seq)) {
                bad++;
            } else {
                memcpy(last, buf, len);
                last_len = len;
                last_seq = seq;
            }
        }
        CHECK(tp_check(last, last_len, last_seq) == NULL, "round %d: last good frame intact",
              round);
        ring_info in;
        int rc = ring_info_get(name, &in);
        CHECK(rc == 0 && in.state == RING_DEAD && in.epoch == epoch,
              "round %d: info says DEAD (rc %d state %d)", round, rc, in.state);
        ring_reader *late = NULL;
        ring_reader_open(&late, name);
        rc = ring_reader_next(late, buf, MAX_PAYLOAD, &len, &seq, &skipped, 0);
        CHECK(rc == 0 && !tp_check(buf, len, seq) && seq == last_seq &&
                  seq + 1 == in.frames_published,
              "round %d: a reader opened after the death gets the newest complete frame "
              "(rc %d seq %llu, ours %llu, published %llu)",
              round, rc, (unsigned long long)seq, (unsigned long long)last_seq,
              (unsigned long long)in.frames_published);
        CHECK(ring_reader_state(late) == RING_DEAD, "round %d: late reader sees DEAD", round);
        ring_reader_destroy(late);
        prev_epoch = epoch;
        rounds_ok++;
    }
    CHECK(mid_write >= 1, "expected at least one kill in the middle of a write, got %d of %d",
          mid_write, ROUNDS);
    CHECK(bad == 0, "expected 0 torn/corrupt frames accepted, got %llu", (unsigned long long)bad);

    /* The last run ends cleanly: CLOSED, and the name is gone. */
    pid_t pid = start_producer(name, sh, salt + 99, 1);
    CHECK(atomic_load(&sh->create_rc) == 0, "clean producer create: %d",
          atomic_load(&sh->create_rc));
    uint64_t t0 = tp_now_ns();
    int got_new = 0;
    while (ring_reader_state(r) != RING_CLOSED && tp_now_ns() - t0 < 10000000000ull) {
        size_t len;
        uint64_t seq, skipped;
        if (ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, 100) == 0 &&
            !tp_check(buf, len, seq) && ring_reader_epoch(r) != prev_epoch)
            got_new++;
    }
    waitpid(pid, NULL, 0);
    CHECK(got_new > 0, "frames from the clean run: %d", got_new);
    CHECK(ring_reader_state(r) == RING_CLOSED, "expected CLOSED after a clean exit, got %d",
          ring_reader_state(r));
    ring_info in;
    CHECK(ring_info_get(name, &in) == -ENOENT, "segment unlinked after a clean exit");
    ring_reader_destroy(r);

    qsort(detect_ns, ROUNDS, sizeof *detect_ns, cmp_u64);
    printf("%d kills, %d of them mid-write (slot after head left odd)\n", ROUNDS, mid_write);
    printf("%d kill rounds: death noticed after median %.1f ms, max %.1f ms (limit 1000 ms)\n",
           rounds_ok, (double)detect_ns[ROUNDS / 2] / 1e6, (double)detect_ns[ROUNDS - 1] / 1e6);
    free(buf);
    free(last);
    return test_finish("test_ring_kill");
}
