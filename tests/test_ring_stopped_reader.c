/* test_ring_stopped_reader: a reader frozen with SIGSTOP must not hold the producer up.
 *
 * Round A stops the reader while it sleeps on the futex (counted in as a waiter), round B
 * while it busily copies frames (usually in the middle of a copy). In both, the producer
 * (this process) then publishes N frames: every publish must return at once with the next
 * sequence number, under an alarm that kills the test if the producer ever blocks. When
 * the reader is continued, the first frame it returns must be the newest one, intact, with
 * skipped counting exactly the frames it missed. No timing decides anything here. */
#include "check.h"
#include "ring.h"
#include "ring_test_util.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define MAX_PAYLOAD (1u << 20)

struct shared {
    atomic_int busy; /* 1: poll with timeout 0 (round B), 0: block */
    atomic_int quit;
    atomic_ullong count;    /* frames returned so far */
    atomic_ullong last_seq; /* of the latest one */
    atomic_ullong last_skipped;
    atomic_ullong prev_seq; /* of the one before it */
    atomic_int verify_all;  /* round B checks 1 frame in 16 until the parent sets this */
    atomic_ullong bad;
    atomic_int sleeping;   /* reader is inside a blocking ring_reader_next */
    atomic_ullong retries; /* ring_reader_retries after the latest frame */
};

static void reader_main(const char *name, struct shared *sh)
{
    ring_reader *r = NULL;
    if (ring_reader_open(&r, name))
        _exit(2);
    uint8_t *buf = malloc(MAX_PAYLOAD);
    while (!atomic_load(&sh->quit)) {
        size_t len;
        uint64_t seq, skipped;
        int busy = atomic_load(&sh->busy);
        atomic_store(&sh->sleeping, !busy);
        int rc = ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, busy ? 0 : 200);
        atomic_store(&sh->sleeping, 0);
        if (rc != 0)
            continue;
        /* Busy copying, the reader spends its time mostly inside the ring's copy, so the stop
         * is likely to land there; the frame after the stop is always checked. */
        if ((!busy || atomic_load(&sh->verify_all) || seq % 16 == 0) && tp_check(buf, len, seq))
            atomic_fetch_add(&sh->bad, 1);
        atomic_store(&sh->prev_seq, atomic_load(&sh->last_seq));
        atomic_store(&sh->last_seq, seq);
        atomic_store(&sh->last_skipped, skipped);
        atomic_store(&sh->retries, ring_reader_retries(r));
        atomic_fetch_add(&sh->count, 1); /* last: the parent reads the others after it */
    }
    ring_reader_destroy(r);
    free(buf);
    _exit(0);
}

static uint64_t k_next, salt;

static int publish(ring_writer *w, size_t len)
{
    void *p;
    size_t cap;
    uint64_t seq = UINT64_MAX;
    ring_writer_begin(w, &p, &cap);
    tp_fill(p, len, k_next, salt);
    int rc = ring_writer_commit(w, len, &seq);
    if (rc || seq != k_next)
        return -1;
    k_next++;
    return 0;
}

static int wait_count(struct shared *sh, uint64_t n, int ms)
{
    for (int i = 0; i < ms && atomic_load(&sh->count) < n; i++)
        tp_sleep_ms(1);
    return atomic_load(&sh->count) >= n;
}

static void stop_round(const char *what, ring_writer *w, pid_t kid, struct shared *sh, int busy)
{
    const int n_stopped = busy ? 1000 : 5000;
    atomic_store(&sh->busy, busy);
    atomic_store(&sh->verify_all, !busy);
    uint64_t c0 = atomic_load(&sh->count);
    if (!busy) {
        /* Feed a few frames, then let the reader fall asleep on the futex. */
        for (int i = 0; i < 10; i++) {
            publish(w, 1000);
            tp_sleep_ms(2);
        }
        CHECK(wait_count(sh, c0 + 1, 5000), "%s: the reader receives frames", what);
        for (int i = 0;
             i < 2000 && !(atomic_load(&sh->sleeping) && atomic_load(&sh->last_seq) == k_next - 1);
             i++)
            tp_sleep_ms(1);
        tp_sleep_ms(20);
    } else {
        /* Keep the reader copying large frames, and freeze it somewhere in that. */
        uint64_t until = atomic_load(&sh->count) + 200;
        for (int i = 0; i < 200000 && atomic_load(&sh->count) < until; i++)
            publish(w, MAX_PAYLOAD - (size_t)(i % 97) * 64);
        CHECK(atomic_load(&sh->count) >= until, "%s: the reader receives frames", what);
        publish(w, MAX_PAYLOAD); /* and the stop follows at once: the reader is copying it */
    }
    kill(kid, SIGSTOP);
    int status = 0;
    waitpid(kid, &status, WUNTRACED);
    CHECK(WIFSTOPPED(status), "%s: reader stopped", what);
    atomic_store(&sh->verify_all, 1);
    uint64_t before = atomic_load(&sh->count);
    uint64_t retries0 = atomic_load(&sh->retries);

    alarm(20); /* a producer that blocks on the stopped reader dies here */
    int failed = 0;
    for (int i = 0; i < n_stopped; i++)
        failed +=
            publish(w, busy ? MAX_PAYLOAD - (size_t)(i % 13) * 512 : 100 + (size_t)i % 900) != 0;
    alarm(0);
    uint64_t newest = k_next - 1;
    CHECK(failed == 0, "%s: %d publishes failed while the reader was stopped", what, failed);
    CHECK(atomic_load(&sh->count) == before, "%s: the stopped reader read nothing", what);
    printf("%s: published %d frames while the reader was stopped (seq %llu..%llu)\n", what,
           n_stopped, (unsigned long long)(newest - n_stopped + 1), (unsigned long long)newest);

    kill(kid, SIGCONT);
    /* A frame the reader had in hand when it froze may be recorded first; the frame it
     * fetches after continuing must be the newest. */
    for (int i = 0; i < 10000 && atomic_load(&sh->last_seq) != newest; i++)
        tp_sleep_ms(1);
    uint64_t seq = atomic_load(&sh->last_seq), skipped = atomic_load(&sh->last_skipped);
    uint64_t prev = atomic_load(&sh->prev_seq), after = atomic_load(&sh->count);
    CHECK(seq == newest, "%s: expected the newest frame %llu after continuing, got %llu", what,
          (unsigned long long)newest, (unsigned long long)seq);
    CHECK(after - before <= 2, "%s: at most the in-hand frame and the newest, got %llu", what,
          (unsigned long long)(after - before));
    CHECK(prev + n_stopped <= newest, "%s: the frame before was from before the stop (%llu)", what,
          (unsigned long long)prev);
    CHECK(skipped == newest - prev - 1, "%s: expected skipped = %llu, got %llu", what,
          (unsigned long long)(newest - prev - 1), (unsigned long long)skipped);
    printf("%s: continued reader returned seq %llu, skipped %llu, discarded %llu stale copies\n",
           what, (unsigned long long)seq, (unsigned long long)skipped,
           (unsigned long long)(atomic_load(&sh->retries) - retries0));
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_stopped_reader\nA SIGSTOPped reader does not stop the producer.");
        return 0;
    }
    char name[64];
    snprintf(name, sizeof name, "stop-%ld", (long)getpid());
    salt = tp_mix((uint64_t)getpid());
    struct shared *sh = tp_shared(sizeof *sh);
    ring_writer *w = NULL;
    int rc =
        ring_writer_create(&w, name, &(ring_writer_opts){.slots = 8, .max_payload = MAX_PAYLOAD});
    CHECK(rc == 0, "create: %d", rc);
    if (rc)
        return test_finish("test_ring_stopped_reader");
    pid_t kid = fork();
    if (kid == 0)
        reader_main(name, sh);

    stop_round("A (stopped asleep on the futex)", w, kid, sh, 0);
    stop_round("B (stopped while copying)", w, kid, sh, 1);

    atomic_store(&sh->quit, 1);
    ring_writer_destroy(w);
    int status;
    waitpid(kid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "reader exit status %d", status);
    CHECK(atomic_load(&sh->bad) == 0, "expected 0 corrupt frames, got %llu",
          (unsigned long long)atomic_load(&sh->bad));
    return test_finish("test_ring_stopped_reader");
}
