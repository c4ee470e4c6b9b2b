/* fuzz_seed: writes the small seed corpus of the fuzz targets: a few frames (with and
 * without attribute, empty) into DIR/frame/ and a few dumps (indexed, cut short, empty) into
 * DIR/dump/. Usage: fuzz_seed DIR (DIR/frame and DIR/dump must exist). */
#include "dump.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static frame *seed_frame(uint32_t n, int attr, uint64_t seq)
{
    frame *f = frame_create(n);
    f->hdr.node_count = n;
    f->hdr.seq = seq;
    f->hdr.time = 0.02 * (double)seq;
    f->hdr.threshold = 0.3f;
    f->hdr.radius = 0.4f;
    float *sp = NULL;
    if (attr)
        frame_array_add(f, "speed", "m/s", 1, &sp);
    for (uint32_t i = 0; i < n; i++) {
        f->nodes[i] = (frame_node){0.1f * (float)i, 0.2f, -0.1f * (float)i, 0.4f};
        if (sp)
            sp[i] = (float)i;
    }
    frame_compute_bounds(f);
    return f;
}

static int write_frame(const char *dir, const char *name, const frame *f)
{
    unsigned char buf[4096];
    long n = frame_encode(f, buf, sizeof buf);
    char path[1024];
    snprintf(path, sizeof path, "%s/frame/%s", dir, name);
    FILE *fp = fopen(path, "wb");
    if (n < 0 || !fp || fwrite(buf, 1, (size_t)n, fp) != (size_t)n) {
        fprintf(stderr, "fuzz_seed: cannot write %s\n", path);
        return 1;
    }
    return fclose(fp) != 0;
}

static int write_dump(const char *dir, const char *name, int frames, int cut)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/dump/%s", dir, name);
    dump_meta m;
    memset(&m, 0, sizeof m);
    m.frame_version = FRAME_VERSION;
    m.ring_abi = 1;
    snprintf(m.producer, sizeof m.producer, "fuzz_seed");
    dump_writer *w;
    if (dump_writer_open(&w, path, &m)) {
        fprintf(stderr, "fuzz_seed: cannot write %s\n", path);
        return 1;
    }
    for (int k = 0; k < frames; k++) {
        frame *f = seed_frame(1 + (uint32_t)k % 3, k % 2, (uint64_t)k);
        dump_writer_append_frame(w, f);
        frame_destroy(f);
    }
    int rc = dump_writer_close(w);
    if (!rc && cut > 0) {
        FILE *fp = fopen(path, "rb+");
        if (!fp)
            return 1;
        fseek(fp, 0, SEEK_END);
        long size = ftell(fp);
        fclose(fp);
        rc = truncate(path, size - cut);
    }
    return rc != 0;
}

int main(int argc, char **argv)
{
    if (argc != 2 || strcmp(argv[1], "--help") == 0) {
        fprintf(argc == 2 ? stdout : stderr, "usage: fuzz_seed DIR\n");
        return argc == 2 ? 0 : 2;
    }
    int bad = 0;
    frame *f = seed_frame(3, 1, 7);
    bad |= write_frame(argv[1], "attr3", f);
    frame_destroy(f);
    f = seed_frame(2, 0, 8);
    bad |= write_frame(argv[1], "plain2", f);
    frame_destroy(f);
    f = seed_frame(0, 0, 0);
    bad |= write_frame(argv[1], "empty", f);
    frame_destroy(f);
    bad |= write_dump(argv[1], "three", 3, 0);
    bad |= write_dump(argv[1], "three-cut", 3, 30);
    bad |= write_dump(argv[1], "empty", 0, 0);
    return bad ? 1 : 0;
}
