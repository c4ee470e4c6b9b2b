/* test_ring_torn: one producer and four reader processes at full speed; frames of varying
 * size, each carrying its own CRC, go round a deliberately small ring (4 slots) so that the
 * producer laps readers in the middle of their copies. No reader may accept a torn or
 * corrupt frame, every reader must actually receive many frames, and the readers together
 * must have caught (and retried) torn copies, or the torn path was never exercised. The readers
 * open before the producer exists and wait for it. */
#include "check.h"
#include "ring.h"
#include "ring_test_util.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#define READERS 4
#define FRAMES 50000
#define MAX_ROUNDS 4
#define MAX_PAYLOAD (96u << 10)

struct reader_result {
    atomic_int ready;
    int absent_at_open;
    int saw_closed;
    int last_rc;
    uint64_t got, bad, nonmono, badskip, skipped, retries, first, last, first_skipped;
    atomic_ullong live_retries; /* ring_reader_retries so far, for the producer to watch */
    char why[96];
};

struct shared {
    struct reader_result r[READERS];
};

static void reader_main(const char *name, struct reader_result *res)
{
    ring_reader *r = NULL;
    if (ring_reader_open(&r, name)) {
        res->last_rc = -1;
        atomic_store(&res->ready, 1);
        _exit(2);
    }
    res->absent_at_open = ring_reader_state(r) == RING_ABSENT;
    atomic_store(&res->ready, 1);
    uint8_t *buf = malloc(MAX_PAYLOAD);
    uint64_t prev = UINT64_MAX, t0 = tp_now_ns();
    for (;;) {
        size_t len = 0;
        uint64_t seq = 0, skipped = 0;
        int rc = ring_reader_next(r, buf, MAX_PAYLOAD, &len, &seq, &skipped, 1000);
        if (rc == 0) {
            const char *why = tp_check(buf, len, seq);
            if (why) {
                if (!res->bad)
                    snprintf(res->why, sizeof res->why, "seq %llu len %zu: %s",
                             (unsigned long long)seq, len, why);
                res->bad++;
            }
            if (prev != UINT64_MAX && seq <= prev)
                res->nonmono++;
            if (prev != UINT64_MAX && seq > prev && skipped != seq - prev - 1)
                res->badskip++;
            if (prev == UINT64_MAX) {
                res->first = seq;
                res->first_skipped = skipped;
            } else {
                res->skipped += skipped;
            }
            res->got++;
            atomic_store(&res->live_retries, ring_reader_retries(r));
            prev = seq;
            res->last = seq;
            continue;
        }
        res->last_rc = rc;
        if (rc == -EAGAIN && ring_reader_state(r) == RING_CLOSED) {
            res->saw_closed = 1;
            break;
        }
        if (rc != -EAGAIN || tp_now_ns() - t0 > 40000000000ull)
            break;
    }
    res->retries = ring_reader_retries(r);
    ring_reader_destroy(r);
    free(buf);
    _exit(0);
}

/* The checker itself must catch a torn mix of two frames, or the test proves nothing. */
static void test_checker(void)
{
    static uint8_t a[4096], b[4096];
    tp_fill(a, sizeof a, 5, 1);
    tp_fill(b, sizeof b, 13, 1); /* 5 + 2 * 4: the frame that overwrites 5 in a 4-slot ring */
    CHECK(tp_check(a, sizeof a, 5) == NULL, "intact payload accepted");
    memcpy(a + 2048, b + 2048, 2048);
    CHECK(tp_check(a, sizeof a, 5) != NULL, "torn payload must be rejected");
    tp_fill(a, sizeof a, 5, 1);
    CHECK(tp_check(a, sizeof a, 6) != NULL, "payload under the wrong seq must be rejected");
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_torn\nProducer + 4 reader processes; no torn frame accepted.");
        return 0;
    }
    test_checker();
    char name[64];
    snprintf(name, sizeof name, "torn-%ld", (long)getpid());
    struct shared *sh = tp_shared(sizeof *sh);
    pid_t kids[READERS];
    for (int i = 0; i < READERS; i++) {
        kids[i] = fork();
        if (kids[i] == 0)
            reader_main(name, &sh->r[i]);
    }
    for (int i = 0; i < READERS; i++)
        while (!atomic_load(&sh->r[i].ready))
            tp_sleep_ms(1);
    tp_sleep_ms(100); /* the readers now wait for a producer that does not exist yet */

    ring_writer *w = NULL;
    int rc =
        ring_writer_create(&w, name, &(ring_writer_opts){.slots = 4, .max_payload = MAX_PAYLOAD});
    CHECK(rc == 0, "create: got %d (%s)", rc, ring_strerror(rc));
    uint64_t published = 0, salt = tp_mix((uint64_t)getpid()), x = salt;
    uint64_t t0 = tp_now_ns();
    /* FRAMES at least; then on, up to MAX_ROUNDS times as many, until some reader has caught
     * a torn copy (on a loaded machine a run of FRAMES sometimes has none) */
    uint64_t target = FRAMES;
    for (uint64_t k = 0; w && k < target; k++) {
        if (k + 1 == target && target < (uint64_t)MAX_ROUNDS * FRAMES) {
            uint64_t seen = 0;
            for (int i = 0; i < READERS; i++)
                seen += atomic_load(&sh->r[i].live_retries);
            if (seen == 0)
                target += FRAMES;
        }
        x = tp_mix(x + k);
        /* Mostly large frames (long copies, many laps), some tiny, every size class. */
        size_t len = TP_MIN + (size_t)(x % 8 == 0 ? x % 64 : x % (MAX_PAYLOAD - TP_MIN + 1));
        void *p;
        size_t cap;
        ring_writer_begin(w, &p, &cap);
        tp_fill(p, len, k, salt);
        uint64_t seq;
        if (ring_writer_commit(w, len, &seq) == 0 && seq == k)
            published++;
    }
    double secs = (double)(tp_now_ns() - t0) / 1e9;
    tp_sleep_ms(50);
    ring_writer_destroy(w);

    int status;
    for (int i = 0; i < READERS; i++) {
        waitpid(kids[i], &status, 0);
        CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0, "reader %d exit status %d", i, status);
    }
    CHECK(published == target, "published %llu of %llu", (unsigned long long)published,
          (unsigned long long)target);
    printf("published %llu frames in %.2f s\n", (unsigned long long)published, secs);
    uint64_t total = 0, retries = 0;
    for (int i = 0; i < READERS; i++) {
        struct reader_result *r = &sh->r[i];
        printf("reader %d: got %llu, skipped %llu, torn copies retried %llu, bad %llu\n", i,
               (unsigned long long)r->got, (unsigned long long)r->skipped,
               (unsigned long long)r->retries, (unsigned long long)r->bad);
        CHECK(r->absent_at_open, "reader %d: expected ABSENT before the producer existed", i);
        CHECK(r->bad == 0, "reader %d: expected 0 torn/corrupt frames, got %llu (first: %s)", i,
              (unsigned long long)r->bad, r->why);
        CHECK(r->nonmono == 0, "reader %d: sequence went backwards %llu times", i,
              (unsigned long long)r->nonmono);
        CHECK(r->badskip == 0, "reader %d: skipped count wrong %llu times", i,
              (unsigned long long)r->badskip);
        CHECK(r->got >= 200, "reader %d: expected >= 200 frames, got %llu", i,
              (unsigned long long)r->got);
        CHECK(r->last == target - 1,
              "reader %d: expected to end on the newest frame %llu, got %llu", i,
              (unsigned long long)(target - 1), (unsigned long long)r->last);
        /* Frames already there when the reader attached are not "skipped"; every later one
         * is either returned or counted. */
        CHECK(r->first_skipped <= r->first, "reader %d: first frame %llu skipped %llu", i,
              (unsigned long long)r->first, (unsigned long long)r->first_skipped);
        CHECK(r->got + r->skipped == r->last - r->first + 1,
              "reader %d: got %llu + skipped %llu != frames %llu..%llu", i,
              (unsigned long long)r->got, (unsigned long long)r->skipped,
              (unsigned long long)r->first, (unsigned long long)r->last);
        CHECK(r->saw_closed, "reader %d: expected to see RING_CLOSED, last rc %d", i, r->last_rc);
        total += r->got;
        retries += r->retries;
    }
    printf("readers accepted %llu frames in total, 0 torn allowed; %llu torn copies caught\n",
           (unsigned long long)total, (unsigned long long)retries);
    /* The test is only worth something if the producer did lap readers mid-copy: the readers
     * must have thrown torn copies away (1..91 in all over 4 readers per 50000 frames on a
     * loaded 2-core machine; the producer goes on for up to 4 x 50000 frames until one is
     * seen; none would mean the torn path was never reached). */
    CHECK(retries > 0,
          "expected the readers to catch and retry torn copies (the producer lapping them "
          "mid-copy), got 0 retries over %d readers",
          READERS);
    return test_finish("test_ring_torn");
}
