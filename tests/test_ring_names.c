/* test_ring_names: ring names, segment permissions, O_EXCL against a live producer, the
 * info/list API, argument errors, and a reader that opens before its producer exists. */
#include "bc_clock.h"
#include "check.h"
#include "frame.h"
#include "ring.h"
#include "ring_test_util.h"

#include <errno.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <utime.h>

static char name_buf[8][96];

static const char *uname(int i, const char *what)
{
    snprintf(name_buf[i], sizeof name_buf[i], "names-%s-%ld", what, (long)getpid());
    return name_buf[i];
}

static int seg_mode(const char *name, mode_t *mode)
{
    char path[160];
    snprintf(path, sizeof path, "/dev/shm/blobcast.%s", name);
    struct stat st;
    if (stat(path, &st) < 0)
        return -errno;
    *mode = st.st_mode & 07777;
    return 0;
}

static void test_valid(void)
{
    char n64[65], n65[66];
    memset(n64, 'a', 64);
    n64[64] = 0;
    memset(n65, 'b', 65);
    n65[65] = 0;
    const char *good[] = {"a", "Z", "0", "sim", "A-Z_a.z-09", "..", "x.y.z", n64};
    const char *bad[] = {"",    n65,     "a/b", "/a", "a b", "h\xc3\xa9llo", "caf\xc3\xa9",
                         "a\n", "tab\t", "a:b", "a*", "~"};
    for (size_t i = 0; i < sizeof good / sizeof *good; i++)
        CHECK(ring_name_valid(good[i]) == 1, "expected \"%s\" valid", good[i]);
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++)
        CHECK(ring_name_valid(bad[i]) == 0, "expected \"%s\" invalid", bad[i]);
    CHECK(ring_name_valid(NULL) == 0, "expected NULL invalid");

    ring_writer *w = NULL;
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        int rc = ring_writer_create(&w, bad[i], NULL);
        CHECK(rc == -EINVAL && w == NULL, "create(\"%s\"): expected -EINVAL, got %d", bad[i], rc);
    }
    ring_reader *r = NULL;
    int rc = ring_reader_open(&r, "a/b");
    CHECK(rc == -EINVAL && r == NULL, "reader_open(a/b): expected -EINVAL, got %d", rc);
    ring_info info;
    rc = ring_info_get(n65, &info);
    CHECK(rc == -EINVAL, "info_get(65 chars): expected -EINVAL, got %d", rc);

    /* A 64-character name is a real segment; one with the pid must fit too. */
    char n64p[65];
    snprintf(n64p, sizeof n64p, "%ld-", (long)getpid());
    memset(n64p + strlen(n64p), 'n', 64 - strlen(n64p));
    n64p[64] = 0;
    ring_writer_opts o = {.slots = 4, .max_payload = 4096};
    rc = ring_writer_create(&w, n64p, &o);
    CHECK(rc == 0, "create(64 chars): expected 0, got %d (%s)", rc, ring_strerror(rc));
    mode_t m = 0;
    CHECK(seg_mode(n64p, &m) == 0, "expected /dev/shm/blobcast.<64 chars> to exist");
    ring_writer_destroy(w);
    CHECK(seg_mode(n64p, &m) == -ENOENT, "expected the segment unlinked after destroy");
}

static void test_modes(void)
{
    ring_writer_opts o = {.slots = 4, .max_payload = 4096};
    ring_writer *w = NULL;
    mode_t m = 0;
    /* A tight umask must not narrow an explicit mode, and the default stays 0600 under a
     * permissive one. */
    mode_t old = umask(0);
    int rc = ring_writer_create(&w, uname(0, "default"), &o);
    CHECK(rc == 0, "create default: got %d", rc);
    CHECK(seg_mode(uname(0, "default"), &m) == 0 && m == 0600,
          "default mode: expected 0600, got %04o", (unsigned)m);
    ring_writer_destroy(w);

    umask(077);
    o.mode = 0644;
    rc = ring_writer_create(&w, uname(1, "wide"), &o);
    CHECK(rc == 0, "create 0644: got %d", rc);
    CHECK(seg_mode(uname(1, "wide"), &m) == 0 && m == 0644, "mode 0644: got %04o", (unsigned)m);
    ring_writer_destroy(w);
    o.mode = 0660;
    rc = ring_writer_create(&w, uname(1, "wide"), &o);
    CHECK(rc == 0 && seg_mode(uname(1, "wide"), &m) == 0 && m == 0660, "mode 0660: rc %d mode %04o",
          rc, (unsigned)m);
    ring_writer_destroy(w);
    umask(old);

    o.mode = 01777;
    rc = ring_writer_create(&w, uname(2, "badmode"), &o);
    CHECK(rc == -EINVAL, "mode 01777: expected -EINVAL, got %d", rc);
    o.mode = 0;
    uint32_t bad_slots[] = {2, 3, 6, 12, 1u << 20};
    for (size_t i = 0; i < sizeof bad_slots / sizeof *bad_slots; i++) {
        o.slots = bad_slots[i];
        rc = ring_writer_create(&w, uname(2, "badslots"), &o);
        CHECK(rc == -EINVAL, "slots %u: expected -EINVAL, got %d", bad_slots[i], rc);
    }
    o.slots = 4;
    o.max_payload = (size_t)1 << 40;
    rc = ring_writer_create(&w, uname(2, "huge"), &o);
    CHECK(rc == -EINVAL, "max_payload 2^40: expected -EINVAL, got %d", rc);
}

struct list_ctx {
    const char *want[2];
    int found[2];
};

static int list_fn(const char *name, void *ctx)
{
    struct list_ctx *c = ctx;
    for (int i = 0; i < 2; i++)
        if (!strcmp(name, c->want[i]))
            c->found[i]++;
    return 0;
}

static void test_exclusive_and_info(void)
{
    const char *a = uname(3, "excl"), *b = uname(4, "other");
    ring_writer *w = NULL, *w2 = NULL, *wb = NULL;
    int rc = ring_writer_create(&w, a, NULL);
    CHECK(rc == 0, "create default opts: got %d", rc);
    if (rc)
        return;
    size_t need = FRAME_HEADER_SIZE + (size_t)100000 * 20;
    CHECK(ring_writer_max_payload(w) >= need, "default max_payload: expected >= %zu, got %zu", need,
          ring_writer_max_payload(w));
    rc = ring_writer_create(&w2, a, NULL);
    CHECK(rc == -EEXIST && w2 == NULL, "second producer: expected -EEXIST, got %d", rc);

    uint8_t buf[4096];
    tp_fill(buf, 1000, 0, 7);
    uint64_t seq = 99;
    CHECK(ring_writer_publish(w, buf, 1000, &seq) == 0 && seq == 0, "publish: seq %llu",
          (unsigned long long)seq);
    tp_fill(buf, 3000, 1, 7);
    CHECK(ring_writer_publish(w, buf, 3000, &seq) == 0 && seq == 1, "publish 2");
    rc = ring_writer_publish(w, buf, ring_writer_max_payload(w) + 1, &seq);
    CHECK(rc == -EMSGSIZE, "oversize publish: expected -EMSGSIZE, got %d", rc);

    ring_info in;
    rc = ring_info_get(a, &in);
    CHECK(rc == 0, "info_get: got %d", rc);
    uint64_t now_ns = bc_clock_ns(CLOCK_REALTIME);
    CHECK(!strcmp(in.name, a), "info name: got %s", in.name);
    CHECK(in.state == RING_LIVE, "info state: expected LIVE, got %d", in.state);
    CHECK(in.abi_major == RING_ABI_MAJOR && in.abi_minor == RING_ABI_MINOR, "abi %u.%u",
          in.abi_major, in.abi_minor);
    CHECK(in.producer_pid == (int32_t)getpid(), "pid: expected %ld, got %d", (long)getpid(),
          in.producer_pid);
    CHECK(in.epoch != 0, "epoch non-zero");
    CHECK(in.slots == 8, "default slots: expected 8, got %u", in.slots);
    CHECK(in.frames_published == 2, "frames_published: expected 2, got %llu",
          (unsigned long long)in.frames_published);
    CHECK(in.last_frame_size == 3000, "last_frame_size: expected 3000, got %zu",
          in.last_frame_size);
    CHECK(in.max_payload == ring_writer_max_payload(w), "max_payload %zu", in.max_payload);
    CHECK(in.segment_size >= 8 * in.max_payload && in.segment_size <= 20u << 20,
          "segment size: got %zu (8 slots of %zu)", in.segment_size, in.max_payload);
    CHECK(in.producer_start_ns <= now_ns && now_ns - in.producer_start_ns < 60000000000ull,
          "start time: %llu vs now %llu", (unsigned long long)in.producer_start_ns,
          (unsigned long long)now_ns);
    CHECK(in.heartbeat_age_ns < 60000000000ull, "heartbeat age %llu",
          (unsigned long long)in.heartbeat_age_ns);

    /* The live producer is untouched by the refused one: a reader gets its frame. */
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, a) == 0, "reader open");
    size_t len = 0;
    uint64_t skipped = 0;
    rc = ring_reader_next(r, buf, 100, &len, &seq, &skipped, 0);
    CHECK(rc == -ENOBUFS && len == 3000,
          "small buffer: expected -ENOBUFS with len 3000, got %d, %zu", rc, len);
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 0);
    CHECK(rc == 0 && seq == 1 && len == 3000 && !tp_check(buf, len, 1),
          "newest frame: rc %d seq %llu len %zu", rc, (unsigned long long)seq, len);
    CHECK(ring_reader_epoch(r) == in.epoch, "reader epoch matches info");
    CHECK(ring_reader_state(r) == RING_LIVE, "reader state LIVE, got %d", ring_reader_state(r));
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 0);
    CHECK(rc == -EAGAIN, "nothing new: expected -EAGAIN, got %d", rc);

    CHECK(ring_writer_create(&wb, b, &(ring_writer_opts){.slots = 4, .max_payload = 512}) == 0,
          "second ring");
    struct list_ctx lc = {{a, b}, {0, 0}};
    rc = ring_list(list_fn, &lc);
    CHECK(rc == 0 && lc.found[0] == 1 && lc.found[1] == 1, "ring_list: rc %d found %d %d", rc,
          lc.found[0], lc.found[1]);

    uint64_t e1 = in.epoch;
    ring_writer_destroy(w);
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 200);
    CHECK(rc == -EAGAIN && ring_reader_state(r) == RING_CLOSED,
          "after destroy: expected -EAGAIN and CLOSED, got %d and %d", rc, ring_reader_state(r));
    rc = ring_info_get(a, &in);
    CHECK(rc == -ENOENT, "info after destroy: expected -ENOENT, got %d", rc);
    rc = ring_writer_create(&w, a, NULL);
    CHECK(rc == 0, "create again after destroy: got %d", rc);
    tp_fill(buf, 500, 0, 8);
    ring_writer_publish(w, buf, 500, NULL);
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 2000);
    CHECK(rc == 0 && seq == 0 && ring_reader_epoch(r) != e1 && ring_reader_state(r) == RING_LIVE,
          "reattach to new run: rc %d seq %llu state %d", rc, (unsigned long long)seq,
          ring_reader_state(r));
    ring_reader_destroy(r);
    ring_writer_destroy(w);
    ring_writer_destroy(wb);
    ring_writer_destroy(NULL);
    ring_reader_destroy(NULL);
}

static void test_reader_first(void)
{
    const char *n = uname(5, "early");
    ring_reader *r = NULL;
    int rc = ring_reader_open(&r, n);
    CHECK(rc == 0 && r, "open before producer: expected 0, got %d", rc);
    CHECK(ring_reader_state(r) == RING_ABSENT, "state before producer: expected ABSENT, got %d",
          ring_reader_state(r));
    uint8_t buf[256];
    size_t len;
    uint64_t seq, skipped;
    uint64_t t0 = tp_now_ns();
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 120);
    uint64_t dt = tp_now_ns() - t0;
    CHECK(rc == -EAGAIN && ring_reader_state(r) == RING_ABSENT,
          "wait without producer: expected -EAGAIN/ABSENT, got %d/%d", rc, ring_reader_state(r));
    CHECK(dt >= 100000000u, "the wait lasted its timeout: %llu ns", (unsigned long long)dt);
    CHECK(ring_reader_epoch(r) == 0 && ring_reader_max_payload(r) == 0, "nothing attached");

    ring_writer *w = NULL;
    CHECK(ring_writer_create(&w, n, &(ring_writer_opts){.slots = 4, .max_payload = 256}) == 0,
          "create");
    tp_fill(buf, 100, 0, 1);
    ring_writer_publish(w, buf, 100, NULL);
    rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, &skipped, 2000);
    CHECK(rc == 0 && len == 100 && seq == 0 && skipped == 0 && !tp_check(buf, len, 0),
          "first frame after waiting: rc %d len %zu seq %llu", rc, len, (unsigned long long)seq);
    CHECK(ring_reader_state(r) == RING_LIVE && ring_reader_max_payload(r) == 256, "live");
    ring_writer_destroy(w);
    CHECK(ring_reader_poll(r) == RING_CLOSED, "poll after close: expected CLOSED");
    ring_reader_destroy(r);
}

/* A creator that died between building its segment and putting it in place leaves a private
 * ".blobcast-new.*" file; the next create removes it once it is old and unlocked. */
static void test_stale_private_segments(void)
{
    char old_path[128], new_path[128];
    snprintf(old_path, sizeof old_path, "/dev/shm/.blobcast-new.%ld.stale", (long)getpid());
    snprintf(new_path, sizeof new_path, "/dev/shm/.blobcast-new.%ld.fresh", (long)getpid());
    int fd = open(old_path, O_CREAT | O_RDWR, 0600), fd2 = open(new_path, O_CREAT | O_RDWR, 0600);
    CHECK(fd >= 0 && fd2 >= 0, "make private segments");
    if (fd >= 0)
        close(fd);
    if (fd2 >= 0)
        close(fd2);
    struct utimbuf t = {time(NULL) - 600, time(NULL) - 600};
    utime(old_path, &t);
    ring_writer *w = NULL;
    CHECK(ring_writer_create(&w, uname(6, "sweep"),
                             &(ring_writer_opts){.slots = 4, .max_payload = 64}) == 0,
          "create");
    struct stat st;
    CHECK(stat(old_path, &st) < 0 && errno == ENOENT, "stale private segment removed");
    CHECK(stat(new_path, &st) == 0, "fresh private segment left alone");
    ring_writer_destroy(w);
    unlink(new_path);
}

/* "default" is each user's own name: two users' programs started without --ring meet in
 * /dev/shm no more (the second was refused: a live producer, or another user's segment). */
static void test_default_per_user(void)
{
    char buf[RING_NAME_MAX + 1], want[40];
    snprintf(want, sizeof want, "default-%lu", (unsigned long)getuid());
    const char *got = ring_name_resolve("default", buf, sizeof buf);
    CHECK(got == buf && strcmp(got, want) == 0 && ring_name_valid(got),
          "resolve(default): expected \"%s\", got \"%s\"", want, got);
    const char *same[] = {"demo", "Default", "default-7", "default.x", "defaul"};
    for (size_t i = 0; i < sizeof same / sizeof *same; i++) {
        got = ring_name_resolve(same[i], buf, sizeof buf);
        CHECK(got == same[i], "resolve(%s): expected the name itself, got \"%s\"", same[i], got);
    }
    CHECK(ring_name_resolve(NULL, buf, sizeof buf) == NULL, "resolve(NULL): expected NULL");
    char tiny[4];
    got = ring_name_resolve("default", tiny, sizeof tiny);
    CHECK(strcmp(got, "default") == 0, "resolve into 4 bytes: expected the name, got \"%s\"", got);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_names\nRing names, modes, O_EXCL, info/list, early readers.");
        return 0;
    }
    test_valid();
    test_default_per_user();
    test_modes();
    test_exclusive_and_info();
    test_reader_first();
    test_stale_private_segments();
    return test_finish("test_ring_names");
}
