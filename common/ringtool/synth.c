/* synth.c: `blobcast-ring synth NAME`: a producer of moving blobs, for testing viewers and
 * the ring without the simulator.
 *
 * The scene: N nodes on the first N points of an n x n x n grid (n = ceil(cbrt N)) filling
 * the box [-0.5, 0.5]^3, spacing h = 1/n. Each node circles its grid point in the xy plane
 * with amplitude 0.3 h and bobs along z at twice the frequency, with a phase and a speed
 * (0.35..0.65 turns per second) that depend only on its index, so a run is reproducible.
 * Support radius R = 2.2 h and threshold T = 0.3 make neighbours blend into one moving
 * surface with ripples, the regime the renderers are built for. The attribute is the
 * node's velocity dp/dt (the array "velocity"). Frame k has seq k, step k and time k / rate.
 */
#include "tool.h"

#include "bc_assert.h"

#include "frame.h"
#include "ring.h"
#include "xalloc.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define SYNTH_PI 3.14159265358979323846

static const char synth_help[] =
    "usage: blobcast-ring synth NAME [--nodes N] [--rate HZ] [--frames K] [--slots S]\n"
    "                           [--mode MODE]\n"
    "Publishes moving blobs into the ring /blobcast.NAME as its producer: N nodes (default\n"
    "64) circling and bobbing inside the box [-0.5,0.5]^3, R = 2.2 x grid spacing,\n"
    "T = 0.3, attribute = speed. --rate: frames per second of wall time (default 60; 0 =\n"
    "as fast as possible); sim time advances 1/rate per frame (1/60 when unpaced).\n"
    "--frames: stop after K frames (default: run until SIGINT/SIGTERM). --slots: ring\n"
    "slots (power of two >= 4; default the ring's). --mode: the segment's permission bits\n"
    "(octal, default 0600; up to 0664: others may never write). If someone truncates the\n"
    "segment, a new one is made and this is noted. Ends by closing the ring cleanly.\n";

/* A hash of the node index in [0, 1): phases and speeds without a random generator. */
static double synth_hash(uint32_t i, uint32_t salt)
{
    uint32_t x = i * 2654435761u ^ salt * 40503u;
    x ^= x >> 15;
    x *= 2246822519u;
    x ^= x >> 13;
    return (double)(x & 0xffffff) / 16777216.0;
}

static void synth_fill(frame *f, uint32_t n_nodes, double t)
{
    uint32_t n = 1;
    while ((uint64_t)n * n * n < n_nodes)
        n++;
    double h = 1.0 / n, a = 0.3 * h;
    f->hdr.node_count = n_nodes;
    f->hdr.radius = (float)(2.2 * h);
    f->hdr.threshold = 0.3f;
    f->hdr.strength = 1.0f;
    float *vel;
    int arc = frame_array_add(f, FRAME_ARRAY_VELOCITY, "m/s", 3, &vel);
    BC_ASSERT(arc == 0); /* a fixed, allowed name */
    for (uint32_t i = 0; i < n_nodes; i++) {
        uint32_t ix = i % n, iy = (i / n) % n, iz = i / (n * n);
        double w = 2 * SYNTH_PI * (0.35 + 0.3 * synth_hash(i, 1));
        double th = w * t + 2 * SYNTH_PI * synth_hash(i, 2);
        double ps = 2 * SYNTH_PI * synth_hash(i, 3);
        double bz = 2 * th + ps;
        f->nodes[i].x = (float)(-0.5 + h * (ix + 0.5) + a * cos(th));
        f->nodes[i].y = (float)(-0.5 + h * (iy + 0.5) + a * sin(th));
        f->nodes[i].z = (float)(-0.5 + h * (iz + 0.5) + 0.5 * a * sin(bz));
        f->nodes[i].r = f->hdr.radius;
        /* d/dt of the above: a w (-sin th, cos th, cos bz). */
        vel[3 * (size_t)i] = (float)(-a * w * sin(th));
        vel[3 * (size_t)i + 1] = (float)(a * w * cos(th));
        vel[3 * (size_t)i + 2] = (float)(a * w * cos(bz));
    }
    frame_compute_bounds(f);
}

int tool_synth(int argc, char **argv)
{
    static const struct option opts[] = {{"help", no_argument, NULL, 'h'},
                                         {"nodes", required_argument, NULL, 'n'},
                                         {"rate", required_argument, NULL, 'r'},
                                         {"frames", required_argument, NULL, 'k'},
                                         {"slots", required_argument, NULL, 's'},
                                         {"mode", required_argument, NULL, 'm'},
                                         {NULL, 0, NULL, 0}};
    unsigned mode = 0600;
    uint64_t nodes = 64, frames = 0, slots = 0;
    double rate = 60;
    int c;
    while ((c = tool_getopt("synth", argc, argv, ":h", opts)) != -1) {
        switch (c) {
        case 'h':
            fputs(synth_help, stdout);
            return TOOL_EXIT_OK;
        case 'n':
            if (tool_parse_u64(optarg, 1, FRAME_MAX_NODES, &nodes))
                return tool_usage_error("synth", "--nodes wants 1..%u, got '%s'", FRAME_MAX_NODES,
                                        optarg);
            break;
        case 'r':
            if (tool_parse_double(optarg, 0, 1e6, &rate))
                return tool_usage_error("synth", "--rate wants 0..1e6 Hz, got '%s'", optarg);
            break;
        case 'k':
            if (tool_opt_frames("synth", optarg, &frames))
                return TOOL_EXIT_USAGE;
            break;
        case 's':
            if (tool_opt_slots("synth", optarg, &slots))
                return TOOL_EXIT_USAGE;
            break;
        case 'm':
            if (tool_opt_mode("synth", optarg, &mode))
                return TOOL_EXIT_USAGE;
            break;
        default:
            return TOOL_EXIT_USAGE;
        }
    }
    const char *name = tool_arg_ring_name("synth", argc, argv);
    if (!name)
        return TOOL_EXIT_USAGE;

    size_t size = frame_wire_size((uint32_t)nodes, 1, 3);
    ring_writer_opts ro = {(uint32_t)slots, size, (mode_t)mode};
    ring_writer *w = NULL;
    int rc = ring_writer_create(&w, name, &ro);
    if (rc)
        return tool_create_failed("synth", name, rc);
    tool_catch_signals();
    frame *f = frame_create((uint32_t)nodes);
    unsigned char *buf = xmalloc(size);
    double dt = rate > 0 ? 1.0 / rate : 1.0 / 60;
    uint64_t t0 = tool_now_ns(), k = 0, recovered = 0;
    int status = TOOL_EXIT_OK;
    for (; !tool_stop && (frames == 0 || k < frames); k++) {
        if (rate > 0)
            tool_sleep_until(t0 + (uint64_t)((double)k * 1e9 / rate));
        if (tool_stop)
            break;
        f->hdr.seq = k;
        f->hdr.step = k;
        f->hdr.time = (double)k * dt;
        synth_fill(f, (uint32_t)nodes, f->hdr.time);
        long len = frame_encode(f, buf, size);
        uint64_t seq;
        rc = len < 0 ? (int)len : ring_writer_publish(w, buf, (size_t)len, &seq);
        tool_writer_note("synth", name, w, &recovered);
        if (rc) {
            status = tool_fail("synth", "publish frame %llu: %s", (unsigned long long)k,
                               len < 0 ? frame_strerror(rc) : ring_strerror(rc));
            break;
        }
    }
    ring_writer_destroy(w);
    free(buf);
    frame_destroy(f);
    return status;
}
