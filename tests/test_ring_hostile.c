/* test_ring_hostile: rings and dumps against careless users and local attackers, through
 * the programs themselves (blobcast-ring and blobcast-view, paths given on the command line).
 *
 *   shrink   a live segment ftruncate'd to 0 and to 8192 under synth, cat, record and a
 *            headless viewer: nobody dies by a signal, cat gets frames again afterwards
 *   api      the same in this process: a reader gets RING_E_SHRUNK, a zero-copy frame is
 *            dropped (RING_E_FRAME_LOST), publish rewrites it; new epoch, reader reattaches
 *   owner    a ring created by another uid (nobody) is refused by cat, info and the viewer,
 *            naming the uid; --allow-owner reads it; a world-writable ring is refused
 *   denied   a 0600 ring of another user: cat, record and the viewer say "Permission
 *            denied" and exit 1 within seconds (record does not wait forever)
 *   corrupt  an empty file, a foreign file and a corrupt head counter at a ring name: cat
 *            costs < 10 % of a core over 3 s (CPU time from wait4) and names the problem
 *            at most about once a second
 *   stall    a SIGSTOPped producer: info and cat say "stalled"; a producer that computes for
 *            3.5 s without a heartbeat (slow, not stopped) is not called stalled
 *   dump     record makes 0600 dumps (--mode widens); a dump never closed says "not closed
 *            cleanly; N frames recovered"
 *   eye      the viewer does not blame --eye/--at when neither was given
 *
 * Usage: test_ring_hostile BLOBCAST-RING BLOBCAST-VIEW all|PART. Another uid needs root
 * (CI runs as root): owner and denied are left out when not root, and then the test exits
 * 77 (skipped) unless something else failed. The programs nobody runs are copies in a
 * directory of ours under /tmp (mode 0755), because the build tree may sit in a directory
 * nobody cannot enter (root's home, a mktemp -d); a child that could not drop to nobody
 * exits 126, one that could not exec 127, and the checks say so.
 */
#include "check.h"

#include "bc_clock.h"

#include "dump.h"
#include "frame.h"
#include "ring.h"
#include "ring_layout.h"

#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define NOBODY 65534

static const char *tool, *viewer;
static char tmpdir[64];
static char tool_nb[128], viewer_nb[128]; /* the copies nobody runs */

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) && errno == EINTR) {
    }
}

/* Starts argv with stdout and stderr to files, as uid (or ourselves when uid < 0). */
static pid_t spawn(char *const argv[], int uid, const char *out, const char *err)
{
    pid_t pid = fork();
    if (pid != 0)
        return pid;
    int o = open(out ? out : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0666);
    int e = open(err ? err : "/dev/null", O_WRONLY | O_CREAT | O_TRUNC, 0666);
    dup2(o, 1);
    dup2(e, 2);
    if (uid >= 0 && (setgroups(0, NULL) || setgid((gid_t)uid) || setuid((uid_t)uid)))
        _exit(126);
    const char *prog = argv[0];
    if (uid >= 0 && prog == tool)
        prog = tool_nb;
    else if (uid >= 0 && prog == viewer)
        prog = viewer_nb;
    execv(prog, argv);
    _exit(127);
}

/* Copies the program at from to to (mode 0755): 0 or -1. */
static int copy_prog(const char *from, const char *to)
{
    char cmd[512];
    snprintf(cmd, sizeof cmd, "cp '%s' '%s' && chmod 0755 '%s'", from, to, to);
    return system(cmd) == 0 ? 0 : -1;
}

/* A child started as nobody ran the program, or the check says why not. */
static int ran_as_nobody(int st, const char *what)
{
    int bad = st != -1 && WIFEXITED(st) && (WEXITSTATUS(st) == 126 || WEXITSTATUS(st) == 127);
    CHECK(!bad, "could not exec %s as nobody (exit %d: %s)", what, WEXITSTATUS(st),
          WEXITSTATUS(st) == 126 ? "could not drop to uid 65534" : "exec failed");
    return !bad;
}

/* Waits up to secs for pid; returns its wait status, or -1 (then it was killed). */
static int wait_for(pid_t pid, double secs, struct rusage *ru)
{
    struct rusage dummy;
    for (double t = 0; t < secs; t += 0.02) {
        int st;
        pid_t got = wait4(pid, &st, WNOHANG, ru ? ru : &dummy);
        if (got == pid)
            return st;
        sleep_s(0.02);
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    return -1;
}

/* 1 while pid runs; does not reap it, so that its status can still be read. */
static int alive(pid_t pid)
{
    siginfo_t si;
    memset(&si, 0, sizeof si);
    return waitid(P_PID, (id_t)pid, &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid == 0;
}

/* Ends a child with SIGTERM; returns its wait status (-1 if it had to be killed). */
static int stop(pid_t pid, struct rusage *ru)
{
    kill(pid, SIGTERM);
    return wait_for(pid, 10, ru);
}

static char *slurp(const char *path)
{
    static char buf[1 << 16];
    buf[0] = 0;
    FILE *f = fopen(path, "r");
    if (!f)
        return buf;
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    return buf;
}

static int count_lines(const char *path, const char *needle)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return 0;
    char line[1024];
    int n = 0;
    while (fgets(line, sizeof line, f))
        n += !needle || strstr(line, needle) != NULL;
    fclose(f);
    return n;
}

static void path_in(char *buf, size_t cap, const char *leaf)
{
    snprintf(buf, cap, "%s/%s", tmpdir, leaf);
}

static void shm_path(char *buf, size_t cap, const char *name)
{
    snprintf(buf, cap, "/dev/shm/blobcast.%s", name);
}

static int shrink(const char *name, off_t size)
{
    char p[128];
    shm_path(p, sizeof p, name);
    int fd = open(p, O_RDWR);
    if (fd < 0)
        return -errno;
    int rc = ftruncate(fd, size) ? -errno : 0;
    close(fd);
    return rc;
}

/* A valid frame of one node at the origin (radius 1). */
static frame *one_node_frame(void)
{
    frame *f = frame_create(4);
    f->hdr.node_count = 1;
    f->nodes[0] = (frame_node){0, 0, 0, 1};
    frame_compute_bounds(f);
    return f;
}

static void ring_name(char *buf, size_t cap, const char *what)
{
    snprintf(buf, cap, "hostile-%s-%ld", what, (long)getpid());
}

/* Waits until the ring exists (a producer started), up to 5 s. */
static int wait_ring(const char *name)
{
    char p[128];
    shm_path(p, sizeof p, name);
    for (int i = 0; i < 250; i++) {
        if (access(p, F_OK) == 0)
            return 0;
        sleep_s(0.02);
    }
    return -1;
}

static void describe(const char *who, int st)
{
    if (st == -1)
        printf("  %s: had to be killed\n", who);
    else if (WIFSIGNALED(st))
        printf("  %s: died by signal %d\n", who, WTERMSIG(st));
    else
        printf("  %s: exit %d\n", who, WEXITSTATUS(st));
}

static int exited(int st, int code)
{
    return st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == code;
}

/* ------------------------------------------------------------------ shrink */

static void test_shrink(void)
{
    char name[64], cat_out[128], cat_err[128], rec_err[128], dump[128], vout[128], verr[128];
    ring_name(name, sizeof name, "shrink");
    path_in(cat_out, sizeof cat_out, "cat.out");
    path_in(cat_err, sizeof cat_err, "cat.err");
    path_in(rec_err, sizeof rec_err, "record.err");
    path_in(dump, sizeof dump, "shrink.bcd");
    path_in(vout, sizeof vout, "view");
    path_in(verr, sizeof verr, "view.err");
    char *synth[] = {(char *)tool, "synth", name, "--rate", "100", NULL};
    pid_t ps = spawn(synth, -1, NULL, NULL);
    CHECK(wait_ring(name) == 0, "synth did not create ring %s", name);
    char *cat[] = {(char *)tool, "cat", name, NULL};
    char *rec[] = {(char *)tool, "record", name, "-o", dump, NULL};
    char *view[] = {(char *)viewer, "--ring", name,    "--backend", "egl",     "--frames", "0",
                    "--size",       "64x48",  "--out", vout,        "--quiet", NULL};
    pid_t pc = spawn(cat, -1, cat_out, cat_err);
    pid_t pr = spawn(rec, -1, NULL, rec_err);
    pid_t pv = spawn(view, -1, NULL, verr);
    sleep_s(1.5);
    /* First with the producer stopped, so that the readers meet the shrunk segment alone;
     * then live, so that the producer meets it while publishing. */
    kill(ps, SIGSTOP);
    CHECK(shrink(name, 0) == 0, "ftruncate to 0");
    sleep_s(0.8);
    kill(ps, SIGCONT);
    sleep_s(0.8);
    int before = count_lines(cat_out, "seq ");
    CHECK(shrink(name, 8192) == 0, "ftruncate to 8192");
    sleep_s(0.8);
    CHECK(shrink(name, 8192 + 4096) == 0, "ftruncate to 12288");
    sleep_s(1.0);
    int after = count_lines(cat_out, "seq ");
    int a_s = alive(ps), a_c = alive(pc), a_r = alive(pr), a_v = alive(pv);
    CHECK(a_s && a_c && a_r && a_v,
          "all alive after the shrinks: synth %d cat %d record %d view %d", a_s, a_c, a_r, a_v);
    CHECK(after > before + 20, "cat got frames after the shrinks: %d lines before, %d after",
          before, after);
    int st_v = stop(pv, NULL), st_r = stop(pr, NULL), st_c = stop(pc, NULL), st_s = stop(ps, NULL);
    describe("synth", st_s);
    describe("cat", st_c);
    describe("record", st_r);
    describe("view", st_v);
    CHECK(exited(st_s, 0), "synth ends normally with 0 on SIGTERM");
    CHECK(exited(st_c, 0), "cat ends normally with 0 on SIGTERM");
    CHECK(exited(st_r, 0), "record ends normally with 0 on SIGTERM");
    CHECK(exited(st_v, 0), "viewer ends normally with 0 on SIGTERM (stderr: %s)", slurp(verr));
}

/* The same through the library, in this process: the zero-copy producer, publish, and a
 * reader that meets the shrunk segment first. */
static void test_api(void)
{
    char name[64];
    ring_name(name, sizeof name, "api");
    ring_writer *w = NULL;
    ring_writer_opts o = {4, 3 * 4096, 0};
    CHECK(ring_writer_create(&w, name, &o) == 0, "create");
    static unsigned char data[3 * 4096];
    memset(data, 7, sizeof data);
    CHECK(ring_writer_publish(w, data, sizeof data, NULL) == 0, "publish");
    CHECK(ring_writer_set_scene(w, "scene!", 6) == 0, "set scene");
    ring_reader *r = NULL;
    CHECK(ring_reader_open(&r, name) == 0, "reader");
    static unsigned char buf[3 * 4096];
    size_t len = 0;
    CHECK(ring_reader_next(r, buf, sizeof buf, &len, NULL, NULL, 1000) == 0, "first frame");
    uint64_t e0 = ring_writer_epoch(w);

    /* The reader meets it while waiting: RING_E_SHRUNK, not SIGBUS. */
    CHECK(shrink(name, 0) == 0, "shrink to 0");
    int rc = ring_reader_next(r, buf, sizeof buf, &len, NULL, NULL, 300);
    CHECK(rc == RING_E_SHRUNK, "reader on a shrunk segment: expected RING_E_SHRUNK, got %d (%s)",
          rc, ring_strerror(rc));

    /* The zero-copy producer, shrunk in the middle of a frame: the frame is dropped and a new
     * segment made. */
    void *p = NULL;
    size_t cap = 0;
    CHECK(ring_writer_begin(w, &p, &cap) == 0 && cap >= sizeof data, "begin");
    CHECK(ring_writer_recoveries(w) == 1, "begin replaced the shrunk segment: %llu",
          (unsigned long long)ring_writer_recoveries(w));
    CHECK(shrink(name, 8192) == 0, "shrink to 8192");
    memcpy(p, data, sizeof data); /* faults on the lost pages: the guard answers */
    rc = ring_writer_commit(w, sizeof data, NULL);
    CHECK(rc == RING_E_FRAME_LOST,
          "commit into a shrunk segment: expected RING_E_FRAME_LOST, got %d", rc);
    CHECK(ring_writer_recoveries(w) == 2 && ring_writer_epoch(w) != e0,
          "a new segment with a new epoch: %llu recoveries",
          (unsigned long long)ring_writer_recoveries(w));

    /* publish writes again into the new segment: nothing lost, the reader reattaches. */
    CHECK(shrink(name, 4096) == 0, "shrink to 4096");
    memset(data, 9, sizeof data);
    CHECK(ring_writer_publish(w, data, sizeof data, NULL) == 0, "publish after the shrink");
    CHECK(ring_writer_recoveries(w) == 3, "publish replaced it: %llu",
          (unsigned long long)ring_writer_recoveries(w));
    rc = ring_reader_next(r, buf, sizeof buf, &len, NULL, NULL, 2000);
    CHECK(rc == 0 && len == sizeof data && buf[0] == 9 && buf[sizeof buf - 1] == 9,
          "the reader reattached and reads the new frame intact: rc %d len %zu", rc, len);
    char scene[16] = "";
    size_t slen = 0;
    CHECK(ring_reader_scene(r, scene, sizeof scene, &slen) == 0 && slen == 6 &&
              memcmp(scene, "scene!", 6) == 0,
          "the new segment carries the scene record again: %zu bytes", slen);
    ring_info in;
    CHECK(ring_info_get(name, &in) == 0 && in.epoch == ring_writer_epoch(w),
          "info sees the new one");
    ring_reader_destroy(r);
    ring_writer_destroy(w);
}

/* ------------------------------------------------------------------ owner */

static void test_owner(void)
{
    char name[64], out[128], err[128], vout[128];
    ring_name(name, sizeof name, "owner");
    path_in(out, sizeof out, "owner.out");
    path_in(err, sizeof err, "owner.err");
    path_in(vout, sizeof vout, "owner-view");
    char *synth[] = {(char *)tool, "synth", name, "--rate", "50", NULL};
    pid_t ps = spawn(synth, NOBODY, NULL, NULL);
    if (wait_ring(name) != 0) {
        int st = alive(ps) ? -1 : wait_for(ps, 1, NULL);
        if (ran_as_nobody(st, tool_nb))
            CHECK(0, "synth as nobody did not create ring %s", name);
    }

    char *cat[] = {(char *)tool, "cat", name, "--frames", "1", "--timeout", "5", NULL};
    int st = wait_for(spawn(cat, -1, out, err), 10, NULL);
    const char *e = slurp(err);
    char want[160];
    snprintf(want, sizeof want,
             "ring '%s' is owned by uid %d; refusing (--allow-owner to override)", name, NOBODY);
    CHECK(exited(st, 1) && strstr(e, want), "cat refuses nobody's ring: exit %d, stderr: %s",
          st == -1 ? -1 : WEXITSTATUS(st), e);
    CHECK(count_lines(out, "seq ") == 0, "cat printed no frame of nobody's ring");

    char *info[] = {(char *)tool, "info", name, NULL};
    st = wait_for(spawn(info, -1, out, err), 10, NULL);
    e = slurp(err);
    CHECK(exited(st, 1) && strstr(e, want), "info refuses nobody's ring: stderr: %s", e);

    char *view[] = {(char *)viewer, "--ring", name,    "--backend", "egl",       "--frames", "1",
                    "--size",       "64x48",  "--out", vout,        "--timeout", "5",        NULL};
    st = wait_for(spawn(view, -1, NULL, err), 20, NULL);
    e = slurp(err);
    CHECK(exited(st, 1) && strstr(e, want), "viewer refuses nobody's ring: stderr: %s", e);

    char *cat_ok[] = {(char *)tool, "cat",           name, "--frames", "1", "--timeout",
                      "5",          "--allow-owner", NULL};
    st = wait_for(spawn(cat_ok, -1, out, err), 10, NULL);
    CHECK(exited(st, 0) && count_lines(out, "seq ") == 1,
          "cat --allow-owner reads nobody's ring: stderr: %s", slurp(err));
    stop(ps, NULL);

    /* Our own ring, widened by chmod so that anyone may write it. */
    ring_name(name, sizeof name, "wide");
    char *synth2[] = {(char *)tool, "synth", name, "--rate", "50", NULL};
    ps = spawn(synth2, -1, NULL, NULL);
    CHECK(wait_ring(name) == 0, "synth did not create ring %s", name);
    char p[128];
    shm_path(p, sizeof p, name);
    CHECK(chmod(p, 0666) == 0, "chmod 0666");
    char *cat2[] = {(char *)tool, "cat", name, "--frames", "1", "--timeout", "5", NULL};
    st = wait_for(spawn(cat2, -1, out, err), 10, NULL);
    e = slurp(err);
    CHECK(exited(st, 1) && strstr(e, "mode 0666") && strstr(e, "--allow-owner"),
          "cat refuses a world-writable ring: stderr: %s", e);
    stop(ps, NULL);
}

/* ------------------------------------------------------------------ denied */

static void test_denied(void)
{
    char name[64], out[128], err[128], dump[128], vout[128];
    ring_name(name, sizeof name, "denied");
    path_in(out, sizeof out, "denied.out");
    path_in(err, sizeof err, "denied.err");
    path_in(dump, sizeof dump, "denied.bcd");
    path_in(vout, sizeof vout, "denied-view");
    char *synth[] = {(char *)tool, "synth", name, "--rate", "50", NULL};
    pid_t ps = spawn(synth, -1, NULL, NULL); /* root's, mode 0600 */
    CHECK(wait_ring(name) == 0, "synth did not create ring %s", name);

    char *cat[] = {(char *)tool, "cat", name, "--frames", "1", "--timeout", "20", NULL};
    int st = wait_for(spawn(cat, NOBODY, out, err), 5, NULL);
    const char *e = slurp(err);
    if (ran_as_nobody(st, tool_nb))
        CHECK(exited(st, 1) && strstr(e, "Permission denied"),
              "cat as nobody on a 0600 ring: exit 1 with Permission denied within 5 s; stderr: %s",
              e);

    char *rec[] = {(char *)tool, "record", name, "-o", dump, NULL};
    st = wait_for(spawn(rec, NOBODY, NULL, err), 5, NULL);
    e = slurp(err);
    if (ran_as_nobody(st, tool_nb))
        CHECK(exited(st, 1) && strstr(e, "Permission denied"),
              "record as nobody: exit 1 with Permission denied within 5 s (not waiting forever); "
              "stderr: %s",
              e);

    char *view[] = {(char *)viewer, "--ring", name,    "--backend", "egl",       "--frames", "1",
                    "--size",       "64x48",  "--out", vout,        "--timeout", "20",       NULL};
    st = wait_for(spawn(view, NOBODY, NULL, err), 10, NULL);
    e = slurp(err);
    if (ran_as_nobody(st, viewer_nb))
        CHECK(exited(st, 1) && strstr(e, "Permission denied"),
              "viewer as nobody: exit 1 with Permission denied within 10 s; stderr: %s", e);
    stop(ps, NULL);
}

/* ------------------------------------------------------------------ corrupt */

/* Runs cat on name for 3 s and checks what it cost and what it said. */
static void cat_costs(const char *name, const char *what)
{
    char out[128], err[128];
    path_in(out, sizeof out, "corrupt.out");
    path_in(err, sizeof err, "corrupt.err");
    char *cat[] = {(char *)tool, "cat", (char *)name, NULL};
    pid_t pc = spawn(cat, -1, out, err);
    sleep_s(3.0);
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    int st = stop(pc, &ru);
    double cpu = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                 (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    int lines = count_lines(err, NULL);
    printf("  %s: cat used %.3f s of CPU over 3 s, %d lines on stderr\n", what, cpu, lines);
    CHECK(exited(st, 0), "%s: cat ends with 0 on SIGTERM", what);
    CHECK(cpu < 0.3, "%s: cat used %.3f s of CPU in 3 s (limit 0.3: 10 %% of a core)", what, cpu);
    CHECK(lines >= 1 && lines <= 5, "%s: the problem named 1..5 times in 3 s, got %d lines: %.300s",
          what, lines, slurp(err));
}

static void test_corrupt(void)
{
    char name[64], p[128];
    ring_name(name, sizeof name, "corrupt");
    shm_path(p, sizeof p, name);

    int fd = open(p, O_RDWR | O_CREAT | O_TRUNC, 0600);
    CHECK(fd >= 0, "create %s", p);
    close(fd);
    cat_costs(name, "empty file");

    fd = open(p, O_RDWR | O_CREAT | O_TRUNC, 0600);
    static unsigned char junk[16384];
    memset(junk, 0x5a, sizeof junk);
    CHECK(write(fd, junk, sizeof junk) == (ssize_t)sizeof junk, "write junk");
    close(fd);
    cat_costs(name, "foreign file");
    unlink(p);

    /* A real ring whose head counter points at a slot holding another frame. */
    ring_writer *w = NULL;
    ring_writer_opts o = {4, 4096, 0};
    CHECK(ring_writer_create(&w, name, &o) == 0, "create ring %s", name);
    frame *f = one_node_frame();
    unsigned char buf[4096];
    long len = frame_encode(f, buf, sizeof buf);
    CHECK(len > 0 && ring_writer_publish(w, buf, (size_t)len, NULL) == 0, "publish");
    fd = open(p, O_RDWR);
    void *m = mmap(NULL, RING_PAGE, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    CHECK(m != MAP_FAILED, "map header");
    struct ring_shm_header *h = m;
    ring_store_relaxed64(&h->sh_head, 12345);
    cat_costs(name, "corrupt head counter");
    munmap(m, RING_PAGE);
    close(fd);
    ring_writer_destroy(w);
    frame_destroy(f);
}

/* ------------------------------------------------------------------ stall */

static void test_stall(void)
{
    char name[64], out[128], err[128];
    ring_name(name, sizeof name, "stall");
    path_in(out, sizeof out, "stall.out");
    path_in(err, sizeof err, "stall.err");
    char *synth[] = {(char *)tool, "synth", name, "--rate", "50", NULL};
    pid_t ps = spawn(synth, -1, NULL, NULL);
    CHECK(wait_ring(name) == 0, "synth did not create ring %s", name);
    char cat_out[128];
    path_in(cat_out, sizeof cat_out, "stall-cat.out");
    char *cat[] = {(char *)tool, "cat", name, NULL};
    pid_t pc = spawn(cat, -1, cat_out, NULL);
    sleep_s(0.5);
    kill(ps, SIGSTOP);
    sleep_s(3.5);
    char *info[] = {(char *)tool, "info", name, NULL};
    int st = wait_for(spawn(info, -1, out, err), 10, NULL);
    const char *o = slurp(out);
    const char *at = strstr(o, "stalled ");
    long secs = at ? strtol(at + 8, NULL, 10) : -1;
    CHECK(exited(st, 0) && secs >= 3 && secs <= 10, "info on a producer stopped 3.5 s ago: %s", o);
    kill(ps, SIGCONT);
    sleep_s(0.5);
    stop(pc, NULL);
    stop(ps, NULL);
    CHECK(count_lines(cat_out, "# producer stalled") == 1, "cat said the producer stalled: %s",
          slurp(cat_out));
    CHECK(count_lines(cat_out, "# producer resumed") == 1, "cat said the producer resumed");

    /* Slow, not stopped: a producer busy on one long step, beating only when it is done. */
    ring_name(name, sizeof name, "slow");
    int pfd[2];
    CHECK(pipe(pfd) == 0, "pipe");
    pid_t slow = fork();
    if (slow == 0) {
        ring_writer *w = NULL;
        frame *f = one_node_frame();
        unsigned char wbuf[4096];
        long wl = frame_encode(f, wbuf, sizeof wbuf);
        if (ring_writer_create(&w, name, NULL) || wl < 0 ||
            ring_writer_publish(w, wbuf, (size_t)wl, NULL))
            _exit(3);
        if (write(pfd[1], "y", 1) != 1)
            _exit(4);
        double t0 = bc_clock_s(CLOCK_MONOTONIC);
        volatile double x = 1.0;
        do { /* the long step: CPU time spent, no heartbeat */
            for (int i = 0; i < 100000; i++)
                x = x * 1.0000001 + 1e-9;
        } while (bc_clock_s(CLOCK_MONOTONIC) - t0 < 3.5);
        ring_writer_publish(w, wbuf, (size_t)wl, NULL);
        for (;;)
            pause();
    }
    char y = 0;
    CHECK(read(pfd[0], &y, 1) == 1 && y == 'y', "the slow producer made its ring");
    close(pfd[0]);
    close(pfd[1]);
    cat[2] = name;
    pc = spawn(cat, -1, cat_out, NULL);
    sleep_s(2.8); /* the heartbeat is older than 2 s now */
    info[2] = name;
    st = wait_for(spawn(info, -1, out, err), 10, NULL);
    o = slurp(out);
    CHECK(exited(st, 0) && strstr(o, "alive") && !strstr(o, "stalled"),
          "info on a producer computing without a heartbeat: alive, not stalled: %s", o);
    sleep_s(1.5);
    stop(pc, NULL);
    kill(slow, SIGKILL);
    waitpid(slow, NULL, 0);
    char shm[128];
    shm_path(shm, sizeof shm, name);
    unlink(shm);
    CHECK(count_lines(cat_out, "seq ") == 2 && count_lines(cat_out, "stalled") == 0,
          "cat: both frames of the slow producer and no stall: %s", slurp(cat_out));
}

/* ------------------------------------------------------------------ dump */

static void test_dump(void)
{
    char name[64], d1[128], d2[128], err[128];
    ring_name(name, sizeof name, "dump");
    path_in(d1, sizeof d1, "private.bcd");
    path_in(d2, sizeof d2, "shared.bcd");
    path_in(err, sizeof err, "dump.err");
    char *synth[] = {(char *)tool, "synth", name, "--rate", "100", NULL};
    pid_t ps = spawn(synth, -1, NULL, NULL);
    CHECK(wait_ring(name) == 0, "synth did not create ring %s", name);
    mode_t old = umask(022);
    char *rec1[] = {(char *)tool, "record", name, "-o", d1, "--frames", "3", NULL};
    char *rec2[] = {(char *)tool, "record", name,     "-o",   d2,
                    "--frames",   "3",      "--mode", "0644", NULL};
    int st1 = wait_for(spawn(rec1, -1, NULL, err), 10, NULL);
    int st2 = wait_for(spawn(rec2, -1, NULL, err), 10, NULL);
    umask(old);
    struct stat s1, s2;
    CHECK(exited(st1, 0) && stat(d1, &s1) == 0 && (s1.st_mode & 0777) == 0600,
          "record makes 0600 dumps: got %04o", (unsigned)(s1.st_mode & 0777));
    CHECK(exited(st2, 0) && stat(d2, &s2) == 0 && (s2.st_mode & 0777) == 0644,
          "record --mode 0644: got %04o", (unsigned)(s2.st_mode & 0777));

    /* -o where it must not write: a full device says why; a symbolic link is not followed;
     * another user's file (mode 0666) is neither written nor truncated. */
    char lnk[128], target[128], foreign[128];
    path_in(lnk, sizeof lnk, "link.bcd");
    path_in(target, sizeof target, "link-target.bcd");
    path_in(foreign, sizeof foreign, "foreign.bcd");
    char *full[] = {(char *)tool, "record", name, "-o", "/dev/full", NULL};
    int st;
    const char *e;
    if (access("/dev/full", W_OK) == 0) { /* some containers make it root's alone */
        st = wait_for(spawn(full, -1, NULL, err), 10, NULL);
        e = slurp(err);
        CHECK(exited(st, 1) && strstr(e, "No space left on device"),
              "record -o /dev/full names ENOSPC: %s", e);
    }
    CHECK(symlink(target, lnk) == 0, "symlink");
    char *via[] = {(char *)tool, "record", name, "-o", lnk, "--frames", "1", NULL};
    st = wait_for(spawn(via, -1, NULL, err), 10, NULL);
    e = slurp(err);
    CHECK(exited(st, 1) && strstr(e, "symbolic link") && access(target, F_OK) != 0,
          "record -o SYMLINK refuses and creates nothing: %s", e);
    if (geteuid() == 0) {
        int fd = open(foreign, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        CHECK(fd >= 0 && write(fd, "theirs", 6) == 6 && fchown(fd, NOBODY, NOBODY) == 0 &&
                  fchmod(fd, 0666) == 0,
              "nobody's file");
        close(fd);
        char *into[] = {(char *)tool, "record", name, "-o", foreign, "--frames", "1", NULL};
        st = wait_for(spawn(into, -1, NULL, err), 10, NULL);
        e = slurp(err);
        struct stat sf;
        CHECK(exited(st, 1) && strstr(e, "another user's file") && stat(foreign, &sf) == 0 &&
                  sf.st_size == 6,
              "record -o another user's 0666 file refuses and leaves it alone: %s", e);
    }
    stop(ps, NULL);

    /* A dump whose writer never closed it, cut exactly after its third record. */
    dump_meta meta;
    memset(&meta, 0, sizeof meta);
    meta.frame_version = FRAME_VERSION;
    dump_writer *w = NULL;
    CHECK(dump_writer_open(&w, d1, &meta) == 0, "open dump");
    frame *f = one_node_frame();
    for (int k = 0; k < 3; k++) {
        f->hdr.seq = (uint64_t)k;
        frame_compute_bounds(f);
        CHECK(dump_writer_append_frame(w, f) == 0, "append %d", k);
    }
    char cmd[512];
    snprintf(cmd, sizeof cmd, "cp %s %s", d1, d2); /* appends reach the file at once */
    CHECK(system(cmd) == 0, "copy the open dump");
    dump_writer_close(w);
    frame_destroy(f);
    dump_reader *r = NULL;
    CHECK(dump_reader_open(&r, d2) == 0, "open the unclosed dump");
    CHECK(dump_reader_count(r) == 3 && dump_reader_error(r)[0] == 0, "3 frames, no damage");
    CHECK(strcmp(dump_reader_note(r), "not closed cleanly; 3 frames recovered") == 0,
          "note on an unclosed dump: '%s'", dump_reader_note(r));
    dump_reader_destroy(r);
    CHECK(dump_reader_open(&r, d1) == 0, "open the closed dump");
    CHECK(dump_reader_note(r)[0] == 0, "no note on a closed dump: '%s'", dump_reader_note(r));
    dump_reader_destroy(r);
}

/* ------------------------------------------------------------------ eye */

static void test_eye(void)
{
    char csv[128], err[128], vout[128];
    path_in(csv, sizeof csv, "far.csv");
    path_in(err, sizeof err, "eye.err");
    path_in(vout, sizeof vout, "eye-view");
    FILE *f = fopen(csv, "w");
    CHECK(f != NULL, "write %s", csv);
    /* 1e18 is the largest coordinate a node file may hold (nodefile.h); R = 1 is too small
     * for that distance: eye and at coincide in double */
    fputs("1e18,1e18,1e18,1\n", f);
    fclose(f);
    char *view[] = {(char *)viewer, "--nodes", csv,     "--backend", "egl", "--frames", "1",
                    "--size",       "64x48",   "--out", vout,        NULL};
    int st = wait_for(spawn(view, -1, NULL, err), 30, NULL);
    const char *e = slurp(err);
    CHECK(exited(st, 1), "viewer fails on a scene it cannot frame");
    CHECK(!strstr(e, "--eye and --at are the same point"),
          "no blame on --eye/--at, which were not given: %s", e);
    CHECK(strstr(e, "cannot frame the scene") != NULL, "the reason is named: %s", e);
}

int main(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "--help")) {
        puts("usage: test_ring_hostile BLOBCAST-RING BLOBCAST-VIEW "
             "all|shrink|api|owner|denied|corrupt|stall|dump|eye\n"
             "Rings and dumps against careless users and local attackers (see the source).");
        return 0;
    }
    if (argc != 4) {
        fprintf(stderr, "usage: test_ring_hostile BLOBCAST-RING BLOBCAST-VIEW "
                        "all|shrink|api|owner|denied|corrupt|stall|dump|eye\n");
        return 2;
    }
    tool = argv[1];
    viewer = argv[2];
    const char *part = argv[3];
    static const struct {
        const char *name;
        void (*fn)(void);
        int needs_root;
    } parts[] = {{"shrink", test_shrink, 0}, {"api", test_api, 0},         {"owner", test_owner, 1},
                 {"denied", test_denied, 1}, {"corrupt", test_corrupt, 0}, {"stall", test_stall, 0},
                 {"dump", test_dump, 0},     {"eye", test_eye, 0}};
    const size_t nparts = sizeof parts / sizeof parts[0];
    int all = !strcmp(part, "all"), found = all;
    for (size_t i = 0; i < nparts; i++)
        found |= !strcmp(part, parts[i].name);
    if (!found) {
        fprintf(stderr, "test_ring_hostile: unknown part '%s'\n", part);
        return 2;
    }
    if (!all && geteuid() != 0)
        for (size_t i = 0; i < nparts; i++)
            if (!strcmp(part, parts[i].name) && parts[i].needs_root)
                test_skip("another uid needs root");
    snprintf(tmpdir, sizeof tmpdir, "/tmp/bc-hostile-XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    if (chown(tmpdir, NOBODY, NOBODY) == 0) /* so that nobody may write its files there */
        chmod(tmpdir, 0777);
    /* nobody's copies of the programs, where nobody can reach them (see the top) */
    char bindir[96];
    snprintf(bindir, sizeof bindir, "%s/bin", tmpdir);
    snprintf(tool_nb, sizeof tool_nb, "%s/blobcast-ring", bindir);
    snprintf(viewer_nb, sizeof viewer_nb, "%s/blobcast-view", bindir);
    if (geteuid() == 0 && (mkdir(bindir, 0755) || chmod(bindir, 0755) || copy_prog(tool, tool_nb) ||
                           copy_prog(viewer, viewer_nb))) {
        fprintf(stderr, "test_ring_hostile: cannot copy the programs into %s\n", bindir);
        return 1;
    }
    int left_out = 0;
    for (size_t i = 0; i < nparts; i++) {
        if (!all && strcmp(part, parts[i].name))
            continue;
        if (parts[i].needs_root && geteuid() != 0) {
            printf("part %s: not run: another uid needs root\n", parts[i].name);
            left_out++;
            continue;
        }
        int before = check_failures;
        parts[i].fn();
        printf("part %s: %s\n", parts[i].name, check_failures == before ? "ok" : "FAILED");
        fflush(stdout);
    }
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0)
        fprintf(stderr, "test_ring_hostile: could not remove %s\n", tmpdir);
    int rc = test_finish("test_ring_hostile");
    if (rc == 0 && left_out)
        test_skip("parts owner and denied need root (a second uid); the others passed");
    return rc;
}
