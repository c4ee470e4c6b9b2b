/* test_view_stop.c: SIGTERM mid-frame ends the viewer within 1 s.
 *
 * A deliberately slow frame (the brute-force pass over 8000 nodes, several seconds on
 * llvmpipe) is started headless; once it is under way (no image written yet), SIGTERM must
 * end the process within 1 s with its clean "interrupted" path: the cast is drawn in chunks
 * with a poll between them (rc_set_poll), so the stop flag is seen within a chunk. If the
 * frame finished before the signal the test cannot tell and fails, saying so. Likewise for
 * SIGINT.
 */
#include "check.h"
#include "view_test_util.h"

#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <time.h>

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void stop_mid_frame(const char *nodes, int sig, const char *tmp)
{
    char bin[512], out[600], log[600], png[700];
    vt_bin("blobcast-view", bin, sizeof bin);
    snprintf(out, sizeof out, "%s/out_%d", tmp, sig);
    snprintf(log, sizeof log, "%s/log_%d.txt", tmp, sig);
    snprintf(png, sizeof png, "%s/frame_00000.png", out);
    char *argv[] = {bin,   "--nodes",  (char *)nodes, "--sum", "brute", "--frames", "3",
                    "--out", out,     "--size",      "320x240", "--backend", "egl",
                    NULL};
    pid_t pid = vt_spawn(argv, log);
    /* wait for the start line (context and ray caster made: the first frame starts) */
    double t0 = now_s();
    int started = 0;
    while (now_s() - t0 < 30.0 && !started) {
        char *l = vt_slurp(log);
        started = l && strstr(l, "blobcast-view: nodes ") != NULL;
        free(l);
        vt_sleep(0.02);
    }
    CHECK(started, "signal %d: the viewer did not start within 30 s", sig);
    vt_sleep(0.8);
    struct stat sb;
    int mid = stat(png, &sb) != 0;
    CHECK(mid, "signal %d: the first frame finished within 0.8 s: not slow enough to test", sig);
    double ts = now_s();
    kill(pid, sig);
    int st = vt_wait(pid, 10.0);
    double dt = now_s() - ts;
    char *l = vt_slurp(log);
    CHECK(st == 0, "signal %d: expected exit status 0 (interrupted), got %d; log: %s", sig, st,
          l ? l : "");
    CHECK(dt <= 1.0, "signal %d: the viewer took %.2f s to stop (at most 1 s)", sig, dt);
    CHECK(l && strstr(l, "interrupted"), "signal %d: no 'interrupted' line; log: %s", sig,
          l ? l : "");
    printf("signal %d: stopped %.3f s after the signal, mid-frame\n", sig, dt);
    free(l);
}

int main(void)
{
    char tmp[128];
    snprintf(tmp, sizeof tmp, "/tmp/test_view_stop_%d", (int)getpid());
    mkdir(tmp, 0755);
    char nodes[256];
    snprintf(nodes, sizeof nodes, "%s/block.csv", tmp);
    FILE *f = fopen(nodes, "w");
    CHECK(f != NULL, "cannot write %s", nodes);
    if (!f)
        return test_finish("test_view_stop");
    fprintf(f, "# threshold=0.3 radius=0.2\n");
    for (int k = 0; k < 20; k++)
        for (int j = 0; j < 20; j++)
            for (int i = 0; i < 20; i++)
                fprintf(f, "%g,%g,%g\n", 0.1 * i, 0.1 * j, 0.1 * k);
    fclose(f);
    stop_mid_frame(nodes, SIGTERM, tmp);
    stop_mid_frame(nodes, SIGINT, tmp);
    vt_rmdir(tmp);
    return test_finish("test_view_stop");
}
