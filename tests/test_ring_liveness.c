/* test_ring_liveness: what makes a producer "live", and who may take a dead producer's name.
 *
 *   readlock   a producer (a child) makes a 0644 ring; a holder (another child, as nobody
 *              when we are root) opens it read-only and waits for an OFD read lock, which it
 *              gets the moment the producer is killed. Then info and an attached reader say
 *              DEAD (the read lock is not the producer's), and a new producer takes the name
 *              while the read lock is still held; the reader follows it (new epoch)
 *   live       the control: a live producer is LIVE to info and to readers, and a second
 *              producer on its name is refused with -EEXIST
 *   claim      a claim file of another user (.blobcast-claim.NAME, needs root) makes a
 *              replacement fail with RING_E_CLAIM, not hang or succeed behind its back
 *   notseg     a directory at the name: RING_E_NOTSEG, not "invalid name"
 *
 * Exit 0 pass, 1 fail; the claim part needs a second uid and is left out when not root
 * (then the exit is 77 if everything else passed).
 */
#include "check.h"
#include "ring.h"
#include "ring_test_util.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define NOBODY 65534
#define MAXP 4096u

static unsigned char buf[MAXP];

static void shm_file(char *p, size_t cap, const char *prefix, const char *name)
{
    snprintf(p, cap, "/dev/shm/%s%s", prefix, name);
}

/* A producer child: makes the ring (mode), publishes one frame, says so on fd, then waits to
 * be killed. */
static pid_t start_producer(const char *name, mode_t mode, int *ready_fd)
{
    int pfd[2];
    if (pipe(pfd))
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(pfd[0]);
        ring_writer *w = NULL;
        ring_writer_opts o = {.slots = 4, .max_payload = MAXP, .mode = mode};
        char c = ring_writer_create(&w, name, &o) == 0 ? 'y' : 'n';
        tp_fill(buf, 100, 0, 1);
        if (c == 'y' && ring_writer_publish(w, buf, 100, NULL))
            c = 'n';
        if (write(pfd[1], &c, 1) != 1)
            _exit(1);
        for (;;)
            pause();
    }
    close(pfd[1]);
    *ready_fd = pfd[0];
    return pid;
}

/* Reads one byte from fd within ms; returns it, or 0. */
static char read_byte(int fd, int ms)
{
    struct pollfd p = {.fd = fd, .events = POLLIN};
    char c = 0;
    if (poll(&p, 1, ms) == 1 && read(fd, &c, 1) != 1)
        c = 0;
    return c;
}

/* A holder child: opens the segment read-only (as nobody when root) and blocks for an OFD
 * read lock; writes 'L' on fd once it has it, then waits to be killed. */
static pid_t start_holder(const char *name, int *locked_fd)
{
    int pfd[2];
    if (pipe(pfd))
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(pfd[0]);
        if (geteuid() == 0 && (setgid(NOBODY) || setuid(NOBODY)))
            _exit(126);
        char p[128];
        shm_file(p, sizeof p, "blobcast.", name);
        int fd = open(p, O_RDONLY);
        struct flock fl = {.l_type = F_RDLCK, .l_whence = SEEK_SET};
        char c = fd >= 0 && fcntl(fd, F_OFD_SETLKW, &fl) == 0 ? 'L' : 'E';
        if (write(pfd[1], &c, 1) != 1)
            _exit(1);
        for (;;)
            pause();
    }
    close(pfd[1]);
    *locked_fd = pfd[0];
    return pid;
}

static void end_child(pid_t pid)
{
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
}

static void test_readlock(void)
{
    char name[64];
    snprintf(name, sizeof name, "live-rl-%ld", (long)getpid());
    int ready = -1, locked = -1;
    pid_t prod = start_producer(name, 0644, &ready);
    CHECK(read_byte(ready, 10000) == 'y', "the producer made ring %s", name);
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    size_t len;
    uint64_t seq;
    CHECK(ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 2000) == 0, "first frame");
    uint64_t e0 = ring_reader_epoch(r);
    pid_t hold = start_holder(name, &locked);
    end_child(prod);
    char c = read_byte(locked, 10000);
    CHECK(c == 'L', "the holder took its read lock once the producer died: got '%c'", c ? c : '0');

    ring_info in;
    int rc = ring_info_get(name, &in);
    CHECK(rc == 0 && in.state == RING_DEAD,
          "info on a dead producer's ring with another's read lock on it: expected DEAD (%d), "
          "got rc %d state %d",
          (int)RING_DEAD, rc, rc ? -1 : (int)in.state);
    ring_state st = ring_reader_poll(r);
    CHECK(st == RING_DEAD, "the attached reader: expected DEAD (%d), got %d", (int)RING_DEAD,
          (int)st);

    ring_writer *w = NULL;
    rc = ring_writer_create(&w, name, &(ring_writer_opts){.slots = 4, .max_payload = MAXP});
    CHECK(rc == 0, "a new producer takes the name while the read lock is held: got %d (%s)", rc,
          ring_strerror(rc));
    if (w) {
        tp_fill(buf, 200, 0, 2);
        CHECK(ring_writer_publish(w, buf, 200, NULL) == 0, "publish");
        rc = ring_reader_next(r, buf, sizeof buf, &len, &seq, NULL, 2000);
        CHECK(rc == 0 && ring_reader_epoch(r) != e0 && len == 200 && !tp_check(buf, len, seq),
              "the reader follows the new producer: rc %d", rc);
        CHECK(ring_reader_state(r) == RING_LIVE, "and calls it live");
    }
    ring_reader_destroy(r);
    ring_writer_destroy(w);
    end_child(hold);
    close(ready);
    close(locked);
    char p[128];
    shm_file(p, sizeof p, "blobcast.", name);
    unlink(p);
}

static void test_live(void)
{
    char name[64];
    snprintf(name, sizeof name, "live-ok-%ld", (long)getpid());
    int ready;
    pid_t prod = start_producer(name, 0644, &ready);
    CHECK(read_byte(ready, 10000) == 'y', "the producer made ring %s", name);
    ring_info in;
    int rc = ring_info_get(name, &in);
    CHECK(rc == 0 && in.state == RING_LIVE, "info on a live producer: rc %d state %d", rc,
          rc ? -1 : (int)in.state);
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0 && ring_reader_poll(r) == RING_LIVE,
          "a reader calls it live");
    ring_writer *w = NULL;
    rc = ring_writer_create(&w, name, NULL);
    CHECK(rc == -EEXIST, "a second producer on a live name: expected -EEXIST, got %d", rc);
    ring_writer_destroy(w);
    ring_reader_destroy(r);
    end_child(prod);
    close(ready);
    char p[128];
    shm_file(p, sizeof p, "blobcast.", name);
    unlink(p);
}

static void test_claim(void)
{
    char name[64], seg[128], claim[128];
    snprintf(name, sizeof name, "live-cl-%ld", (long)getpid());
    shm_file(seg, sizeof seg, "blobcast.", name);
    shm_file(claim, sizeof claim, ".blobcast-claim.", name);
    int ready;
    pid_t prod = start_producer(name, 0600, &ready);
    CHECK(read_byte(ready, 10000) == 'y', "the producer made ring %s", name);
    end_child(prod);
    close(ready);
    int fd = open(claim, O_RDWR | O_CREAT | O_EXCL, 0666);
    CHECK(fd >= 0 && fchown(fd, NOBODY, NOBODY) == 0, "a claim file of nobody's");
    if (fd >= 0)
        close(fd);
    ring_writer *w = NULL;
    int rc = ring_writer_create(&w, name, NULL);
    CHECK(rc == RING_E_CLAIM, "replacing with another user's claim file there: expected %d, got %d",
          RING_E_CLAIM, rc);
    ring_writer_destroy(w);
    unlink(claim);
    w = NULL;
    rc = ring_writer_create(&w, name, NULL);
    CHECK(rc == 0, "and once it is gone, the dead ring is replaced: %d", rc);
    CHECK(access(claim, F_OK) != 0, "the replacement leaves no claim file behind");
    ring_writer_destroy(w);
    unlink(seg);
}

static void test_notseg(void)
{
    char name[64], seg[128];
    snprintf(name, sizeof name, "live-dir-%ld", (long)getpid());
    shm_file(seg, sizeof seg, "blobcast.", name);
    CHECK(mkdir(seg, 0755) == 0, "mkdir %s", seg);
    ring_writer *w = NULL;
    int rc = ring_writer_create(&w, name, NULL);
    CHECK(rc == RING_E_NOTSEG, "a directory at the name: expected RING_E_NOTSEG (%d), got %d (%s)",
          RING_E_NOTSEG, rc, ring_strerror(rc));
    ring_writer_destroy(w);
    rmdir(seg);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_liveness\nA read lock never makes a dead ring live (see source).");
        return 0;
    }
    test_live();
    test_readlock();
    test_notseg();
    int skipped = geteuid() != 0;
    if (skipped)
        printf("part claim: not run: another uid needs root\n");
    else
        test_claim();
    int rc = test_finish("test_ring_liveness");
    if (rc == 0 && skipped)
        test_skip("the claim part needs root");
    return rc;
}
