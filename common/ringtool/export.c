/* export.c: `blobcast-ring export FILE --csv|--ply`: a dump's frames as text for other tools.
 *
 * CSV: a header row "frame,time,x,y,z,radius,attr", then one row per node of every frame
 * (or of frame K): frame is the 0-based index in the dump (the K of --frame), time the
 * frame's sim time; attr is empty when the frame has no attribute. PLY: ASCII, one frame's
 * nodes as vertices with float properties x y z radius attr (attr 0 when absent) and the
 * frame's seq, time, T and R in comments. Numbers are printed in the shortest form that
 * reads back to the same float or double.
 */
#include "tool.h"

#include "dump.h"
#include "frame.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

static const char export_help[] =
    "usage: blobcast-ring export FILE --csv|--ply [--frame K] [-o OUT]\n"
    "Writes the frames of the dump FILE as text, to OUT or stdout.\n"
    "  --csv   header row frame,time,x,y,z,radius,attr then one row per node; every frame\n"
    "          unless --frame K (frame = 0-based index in the dump; attr empty if none)\n"
    "  --ply   ASCII PLY of one frame (--frame K, default 0): vertices x y z radius attr\n"
    "A damaged dump exports the frames before the damage, reports it and exits 1.\n"
    "Progress on stderr every second.\n";

static int export_csv_frame(FILE *o, uint64_t k, const frame *f)
{
    char t[32], a[5][32];
    tool_fmt_double(t, sizeof t, f->hdr.time);
    int has_attr = (f->hdr.flags & FRAME_FLAG_ATTR) != 0;
    for (uint32_t i = 0; i < f->hdr.node_count; i++) {
        const frame_node *n = &f->nodes[i];
        if (fprintf(o, "%llu,%s,%s,%s,%s,%s,%s\n", (unsigned long long)k, t,
                    tool_fmt_float(a[0], 32, n->x), tool_fmt_float(a[1], 32, n->y),
                    tool_fmt_float(a[2], 32, n->z), tool_fmt_float(a[3], 32, n->r),
                    has_attr ? tool_fmt_float(a[4], 32, f->attr[i]) : "") < 0)
            return -EIO;
    }
    return 0;
}

static int export_ply(FILE *o, uint64_t k, const frame *f)
{
    char t[32], a[5][32];
    int has_attr = (f->hdr.flags & FRAME_FLAG_ATTR) != 0;
    fprintf(o,
            "ply\nformat ascii 1.0\ncomment blobcast frame %llu seq %llu time %s\n"
            "comment threshold %s radius %s strength %s attr_kind %u\n"
            "element vertex %u\nproperty float x\nproperty float y\nproperty float z\n"
            "property float radius\nproperty float attr\nend_header\n",
            (unsigned long long)k, (unsigned long long)f->hdr.seq,
            tool_fmt_double(t, sizeof t, f->hdr.time), tool_fmt_float(a[0], 32, f->hdr.threshold),
            tool_fmt_float(a[1], 32, f->hdr.radius), tool_fmt_float(a[2], 32, f->hdr.strength),
            has_attr ? f->hdr.attr_kind : 0, f->hdr.node_count);
    for (uint32_t i = 0; i < f->hdr.node_count; i++) {
        const frame_node *n = &f->nodes[i];
        if (fprintf(o, "%s %s %s %s %s\n", tool_fmt_float(a[0], 32, n->x),
                    tool_fmt_float(a[1], 32, n->y), tool_fmt_float(a[2], 32, n->z),
                    tool_fmt_float(a[3], 32, n->r),
                    tool_fmt_float(a[4], 32, has_attr ? f->attr[i] : 0.0f)) < 0)
            return -EIO;
    }
    return 0;
}

int tool_export(int argc, char **argv)
{
    static const struct option opts[] = {
        {"help", no_argument, NULL, 'h'},         {"csv", no_argument, NULL, 'c'},
        {"ply", no_argument, NULL, 'p'},          {"frame", required_argument, NULL, 'k'},
        {"output", required_argument, NULL, 'o'}, {NULL, 0, NULL, 0}};
    int csv = 0, ply = 0, one = 0;
    uint64_t which = 0;
    const char *out = NULL;
    int c;
    while ((c = tool_getopt("export", argc, argv, ":ho:", opts)) != -1) {
        switch (c) {
        case 'h':
            fputs(export_help, stdout);
            return TOOL_EXIT_OK;
        case 'c':
            csv = 1;
            break;
        case 'p':
            ply = 1;
            break;
        case 'o':
            out = optarg;
            break;
        case 'k':
            if (tool_parse_u64(optarg, 0, UINT64_MAX, &which))
                return tool_usage_error("export", "--frame wants an index >= 0, got '%s'", optarg);
            one = 1;
            break;
        default:
            return TOOL_EXIT_USAGE;
        }
    }
    if (optind != argc - 1)
        return tool_usage_error("export", "expected one dump FILE");
    if (csv + ply != 1)
        return tool_usage_error("export", "give exactly one of --csv and --ply");
    const char *path = argv[optind];
    dump_reader *d = NULL;
    int rc = dump_reader_open(&d, path);
    if (rc)
        return tool_fail("export", "cannot read dump '%s': %s", path, dump_strerror(rc));
    int status = TOOL_EXIT_OK;
    uint64_t n = dump_reader_count(d);
    if (dump_reader_error(d)[0]) {
        tool_note("export", "%s: %s", path, dump_reader_error(d));
        status = TOOL_EXIT_FAIL; /* export what is there, but say it was not all */
    } else if (dump_reader_note(d)[0]) {
        tool_note("export", "%s: %s", path, dump_reader_note(d));
    }
    if ((one || ply) && which >= n) {
        dump_reader_destroy(d);
        return tool_fail("export", "dump '%s' has %llu frames; no frame %llu", path,
                         (unsigned long long)n, (unsigned long long)which);
    }
    FILE *o = out ? fopen(out, "w") : stdout;
    if (!o) {
        int e = errno;
        dump_reader_destroy(d);
        return tool_fail("export", "cannot write '%s': %s", out, strerror(e));
    }
    frame *f = frame_create(1024);
    tool_progress prog = {0};
    uint64_t lo = one || ply ? which : 0, hi = one || ply ? which + 1 : n;
    if (csv && fputs("frame,time,x,y,z,radius,attr\n", o) < 0)
        rc = -EIO;
    for (uint64_t k = lo; k < hi && !rc; k++) {
        if (dump_reader_frame(d, k, f)) {
            status = tool_fail("export", "%s: %s", path, dump_reader_error(d));
            break;
        }
        rc = csv ? export_csv_frame(o, k, f) : export_ply(o, k, f);
        if (tool_progress_due(&prog))
            tool_note("export", "frame %llu/%llu", (unsigned long long)k + 1,
                      (unsigned long long)n);
    }
    if ((o != stdout ? fclose(o) : fflush(o)) != 0 || rc)
        status = tool_fail("export", "write error on %s", out ? out : "stdout");
    frame_destroy(f);
    dump_reader_destroy(d);
    return status;
}
