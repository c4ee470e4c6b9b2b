/* replay.c: `blobcast-ring replay FILE --ring NAME`: a dump as a producer.
 *
 * Frames are published at the pace of their recorded sim times divided by --rate (a speed
 * multiplier; 0 = as fast as possible): frame k goes out at start + (t_k - t_0) / rate.
 * With --loop the dump repeats; each pass adds a fixed offset to seq and time so that both
 * keep increasing: the seq span of the dump (last - first + 1) and its duration plus one
 * mean frame interval (1/60 s for a one-frame dump). Frames that fail to read (a damaged
 * dump) are reported and skipped. SIGINT/SIGTERM, or the end without --loop, close the ring.
 */
#include "tool.h"

#include "dump.h"
#include "frame.h"
#include "ring.h"
#include "xalloc.h"

#include <stdio.h>
#include <stdlib.h>

static const char replay_help[] =
    "usage: blobcast-ring replay FILE --ring NAME [--loop] [--rate X] [--slots S] [--mode M]\n"
    "Publishes the frames of the dump FILE into the ring /blobcast.NAME as its producer,\n"
    "paced by their recorded sim times. --rate: speed multiplier (default 1; 2 = twice as\n"
    "fast; 0 = as fast as possible). --loop: repeat forever, seq and time renumbered to keep\n"
    "increasing. --slots: ring slots (power of two >= 4). --mode: the segment's permission\n"
    "bits (octal, default 0600; up to 0664). Ends at the end of the dump (or on\n"
    "SIGINT/SIGTERM) by closing the ring. Progress on stderr every second.\n";

typedef struct {
    unsigned mode;
    const char *name;
    const char *path;
    int loop;
    double rate;
    uint64_t slots;
} replay_opts;

/* Parses the command line into o; returns -1 to go on, else the exit status. */
static int replay_parse(int argc, char **argv, replay_opts *o)
{
    static const struct option opts[] = {{"help", no_argument, NULL, 'h'},
                                         {"ring", required_argument, NULL, 'R'},
                                         {"loop", no_argument, NULL, 'l'},
                                         {"rate", required_argument, NULL, 'r'},
                                         {"slots", required_argument, NULL, 's'},
                                         {"mode", required_argument, NULL, 'm'},
                                         {NULL, 0, NULL, 0}};
    o->mode = 0600;
    o->name = NULL;
    o->path = NULL;
    o->loop = 0;
    o->rate = 1;
    o->slots = 0;
    int c;
    while ((c = tool_getopt("replay", argc, argv, ":h", opts)) != -1) {
        switch (c) {
        case 'h':
            fputs(replay_help, stdout);
            return TOOL_EXIT_OK;
        case 'R':
            o->name = optarg;
            break;
        case 'l':
            o->loop = 1;
            break;
        case 'r':
            if (tool_parse_double(optarg, 0, 1e9, &o->rate))
                return tool_usage_error("replay", "--rate wants a multiplier >= 0, got '%s'",
                                        optarg);
            break;
        case 's':
            if (tool_opt_slots("replay", optarg, &o->slots))
                return TOOL_EXIT_USAGE;
            break;
        case 'm':
            if (tool_opt_mode("replay", optarg, &o->mode))
                return TOOL_EXIT_USAGE;
            break;
        default:
            return TOOL_EXIT_USAGE;
        }
    }
    if (optind != argc - 1)
        return tool_usage_error("replay", "expected one dump FILE");
    if (!o->name)
        return tool_usage_error("replay", "missing --ring NAME");
    if (tool_opt_ring_name("replay", &o->name))
        return TOOL_EXIT_USAGE;
    o->path = argv[optind];
    return -1;
}

/* The dump's n frames: the largest frame size, the first time t0, and the seq and time
 * offsets one --loop pass adds. */
static size_t replay_scan(dump_reader *d, uint64_t n, double *t0, uint64_t *seq_span,
                          double *period)
{
    size_t max = 0;
    for (uint64_t k = 0; k < n; k++) {
        size_t sz = 0;
        dump_reader_frame_size(d, k, &sz);
        if (sz > max)
            max = sz;
    }
    uint64_t seq0, seq1;
    double t1;
    dump_reader_frame_info(d, 0, &seq0, t0);
    dump_reader_frame_info(d, n - 1, &seq1, &t1);
    *seq_span = seq1 >= seq0 ? seq1 - seq0 + 1 : n;
    *period = t1 > *t0 ? (t1 - *t0) * (double)n / (double)(n > 1 ? n - 1 : 1) : 1.0 / 60;
    if (n == 1)
        *period = 1.0 / 60;
    return max;
}

/* Sleeps until wall-clock due. Long gaps (a slow --rate) are slept in pieces with a
 * heartbeat between, so that `info` does not show a stale producer. */
static void replay_wait(ring_writer *w, uint64_t due)
{
    while (!tool_stop && tool_now_ns() + 500000000ull < due) {
        tool_sleep_until(tool_now_ns() + 500000000ull);
        ring_writer_heartbeat(w);
    }
    tool_sleep_until(due);
}

/* Encodes f (dump frame k) into buf and publishes it; returns the exit status. */
static int replay_publish(ring_writer *w, const char *name, const frame *f, unsigned char *buf,
                          size_t max, uint64_t k, uint64_t *recovered)
{
    long len = frame_encode(f, buf, max);
    uint64_t seq;
    int rc = len < 0 ? (int)len : ring_writer_publish(w, buf, (size_t)len, &seq);
    tool_writer_note("replay", name, w, recovered);
    if (rc)
        return tool_fail("replay", "publish frame %llu: %s", (unsigned long long)k,
                         len < 0 ? frame_strerror(rc) : ring_strerror(rc));
    return TOOL_EXIT_OK;
}

/* Creates the ring for frames of up to max bytes, with the dump's static scene (for the
 * viewers); returns the exit status. */
static int replay_ring_open(ring_writer **w, const replay_opts *o, dump_reader *d, size_t max)
{
    ring_writer_opts ro = {(uint32_t)o->slots, max, (mode_t)o->mode};
    int rc = ring_writer_create(w, o->name, &ro);
    if (rc)
        return tool_create_failed("replay", o->name, rc);
    const void *scene;
    size_t scene_len;
    dump_reader_scene(d, &scene, &scene_len);
    if (scene_len > 0 && (rc = ring_writer_set_scene(*w, scene, scene_len)) != 0)
        tool_note("replay", "scene geometry left out: %s", ring_strerror(rc));
    return TOOL_EXIT_OK;
}

int tool_replay(int argc, char **argv)
{
    replay_opts o;
    int prc = replay_parse(argc, argv, &o);
    if (prc >= 0)
        return prc;
    const char *path = o.path, *name = o.name;
    dump_reader *d = NULL;
    int rc = dump_reader_open(&d, path);
    if (rc)
        return tool_fail("replay", "cannot read dump '%s': %s", path, dump_strerror(rc));
    if (dump_reader_error(d)[0])
        tool_note("replay", "%s: %s", path, dump_reader_error(d));
    else if (dump_reader_note(d)[0])
        tool_note("replay", "%s: %s", path, dump_reader_note(d));
    uint64_t n = dump_reader_count(d);
    if (n == 0) {
        dump_reader_destroy(d);
        return tool_fail("replay", "dump '%s' holds no frames", path);
    }
    uint64_t seq_span;
    double t0, period;
    size_t max = replay_scan(d, n, &t0, &seq_span, &period);

    ring_writer *w = NULL;
    rc = replay_ring_open(&w, &o, d, max);
    if (rc) {
        dump_reader_destroy(d);
        return rc;
    }
    tool_catch_signals();
    frame *f = frame_create(1024);
    unsigned char *buf = xmalloc(max);
    tool_progress prog = {0};
    uint64_t start = tool_now_ns(), published = 0, bad = 0, recovered = 0;
    int status = TOOL_EXIT_OK;
    for (uint64_t pass = 0; !tool_stop && (pass == 0 || o.loop); pass++) {
        uint64_t ok_this_pass = 0;
        for (uint64_t k = 0; k < n && !tool_stop; k++) {
            if (dump_reader_frame(d, k, f)) {
                if (pass == 0) {
                    bad++;
                    tool_note("replay", "%s: %s (skipped)", path, dump_reader_error(d));
                }
                continue;
            }
            f->hdr.seq += pass * seq_span;
            f->hdr.time += (double)pass * period;
            if (o.rate > 0) {
                double wall = (f->hdr.time - t0) / o.rate;
                replay_wait(w, start + (uint64_t)(wall > 0 ? wall * 1e9 : 0));
                if (tool_stop)
                    break;
            }
            status = replay_publish(w, name, f, buf, max, k, &recovered);
            if (status)
                goto out;
            published++;
            ok_this_pass++;
            if (tool_progress_due(&prog))
                tool_note("replay", "frame %llu/%llu, pass %llu, %llu published",
                          (unsigned long long)k + 1, (unsigned long long)n,
                          (unsigned long long)pass + 1, (unsigned long long)published);
        }
        if (ok_this_pass == 0 && !tool_stop) {
            status = tool_fail("replay", "no readable frame in '%s'", path);
            break;
        }
    }
out:
    if (status == TOOL_EXIT_OK)
        tool_note("replay", "%llu frames published to ring '%s'%s", (unsigned long long)published,
                  name, bad ? ", some frames unreadable (see above)" : "");
    ring_writer_destroy(w);
    free(buf);
    frame_destroy(f);
    dump_reader_destroy(d);
    return status;
}
