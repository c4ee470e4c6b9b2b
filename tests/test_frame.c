/* test_frame: the frame wire form round-trips, and validation rejects every kind of bad
 * field (frame.h lists them), on the wire (frame_decode) and in memory (frame_validate). */
#include "check.h"
#include "frame.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define N 7

static frame *make_frame(int with_attr)
{
    frame *f = frame_create(N);
    f->hdr.seq = 1234567890123ull;
    f->hdr.step = 42;
    f->hdr.time = 1.25;
    f->hdr.node_count = N;
    f->hdr.threshold = 0.3f;
    f->hdr.radius = 0.2f;
    f->hdr.strength = 1.0f;
    if (with_attr) {
        f->hdr.flags = FRAME_FLAG_ATTR;
        f->hdr.attr_kind = FRAME_ATTR_SPEED;
    }
    for (int i = 0; i < N; i++) {
        f->nodes[i] =
            (frame_node){0.1f * (float)i, -0.05f * (float)i, 0.5f, 0.2f + 0.01f * (float)i};
        f->attr[i] = 2.0f * (float)i;
    }
    frame_compute_bounds(f);
    return f;
}

static size_t encode(const frame *f, unsigned char *buf, size_t cap)
{
    long n = frame_encode(f, buf, cap);
    CHECK(n > 0, "frame_encode: expected a length, got %ld", n);
    return n > 0 ? (size_t)n : 0;
}

static void put_f32(unsigned char *b, size_t off, float v)
{
    memcpy(b + off, &v, 4);
}

static void put_u32(unsigned char *b, size_t off, uint32_t v)
{
    memcpy(b + off, &v, 4);
}

static void expect_decode(const unsigned char *buf, size_t len, int want, const char *what)
{
    frame *d = frame_create(1);
    int rc = frame_decode(d, buf, len);
    CHECK(rc == want, "%s: expected %d (%s), got %d (%s)", what, want, frame_strerror(want), rc,
          frame_strerror(rc));
    frame_destroy(d);
}

static void test_round_trip(int with_attr)
{
    frame *f = make_frame(with_attr);
    CHECK(frame_validate(f, NULL) == 0, "valid frame rejected: %s",
          frame_strerror(frame_validate(f, NULL)));
    unsigned char buf[2048], again[2048];
    size_t len = encode(f, buf, sizeof buf);
    CHECK(len == frame_wire_size(N, with_attr), "expected wire size %zu, got %zu",
          frame_wire_size(N, with_attr), len);
    CHECK(len == (size_t)(FRAME_HEADER_SIZE + 16 * N + (with_attr ? 4 * N : 0)),
          "wire size %zu disagrees with the documented layout", len);
    CHECK(frame_encode(f, buf, len - 1) == FRAME_E_SHORT, "encode into a short buffer accepted");

    frame *d = frame_create(1); /* too small: decode must grow it */
    int rc = frame_decode(d, buf, len);
    CHECK(rc == 0, "decode of a valid frame: expected 0, got %s", frame_strerror(rc));
    CHECK(d->capacity >= N, "decode did not grow capacity: %u", d->capacity);
    CHECK(d->hdr.seq == f->hdr.seq, "seq: expected %llu, got %llu", (unsigned long long)f->hdr.seq,
          (unsigned long long)d->hdr.seq);
    CHECK(d->hdr.step == 42, "step: expected 42, got %llu", (unsigned long long)d->hdr.step);
    CHECK(d->hdr.time == 1.25, "time: expected 1.25, got %g", d->hdr.time);
    CHECK(d->hdr.node_count == N, "node_count: expected %d, got %u", N, d->hdr.node_count);
    CHECK(d->hdr.flags == f->hdr.flags, "flags: expected %u, got %u", f->hdr.flags, d->hdr.flags);
    CHECK(memcmp(d->nodes, f->nodes, N * sizeof *f->nodes) == 0, "nodes differ after decode");
    if (with_attr)
        CHECK(memcmp(d->attr, f->attr, N * sizeof *f->attr) == 0, "attr differs after decode");
    size_t len2 = encode(d, again, sizeof again);
    CHECK(len2 == len && memcmp(buf, again, len) == 0, "re-encoded bytes differ (%zu vs %zu)", len2,
          len);

    /* The documented offsets. */
    uint32_t magic, count;
    memcpy(&magic, buf, 4);
    memcpy(&count, buf + 32, 4);
    CHECK(magic == FRAME_MAGIC && memcmp(buf, "BCFR", 4) == 0, "magic bytes wrong");
    CHECK(count == N, "node_count at offset 32: expected %d, got %u", N, count);
    float x1;
    memcpy(&x1, buf + FRAME_HEADER_SIZE + 16, 4);
    CHECK(x1 == f->nodes[1].x, "node 1 x at offset 96: expected %g, got %g", f->nodes[1].x, x1);

    frame_header h;
    CHECK(frame_decode_header(&h, buf, len) == 0 && h.node_count == N,
          "frame_decode_header failed on a valid frame");
    frame_destroy(d);
    frame_destroy(f);
}

static void test_bounds(void)
{
    frame *f = make_frame(0);
    float lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < N; i++) {
        lo = fminf(lo, f->nodes[i].x - f->nodes[i].r);
        hi = fmaxf(hi, f->nodes[i].x + f->nodes[i].r);
    }
    CHECK(f->hdr.bounds_min[0] == lo && f->hdr.bounds_max[0] == hi,
          "bounds x: expected [%g, %g], got [%g, %g]", lo, hi, f->hdr.bounds_min[0],
          f->hdr.bounds_max[0]);
    frame_destroy(f);
}

/* NaN, +Inf and -Inf in every float header field and in every node field. */
static void test_nonfinite(void)
{
    static const float bad[3] = {NAN, INFINITY, -INFINITY};
    frame *f = make_frame(1);
    unsigned char buf[2048], w[2048];
    size_t len = encode(f, buf, sizeof buf);
    char what[128];

    /* Header floats: threshold, radius, bounds (6), strength. */
    static const size_t f32_off[] = {40, 44, 48, 52, 56, 60, 64, 68, 72};
    for (size_t j = 0; j < sizeof f32_off / sizeof *f32_off; j++)
        for (int b = 0; b < 3; b++) {
            memcpy(w, buf, len);
            put_f32(w, f32_off[j], bad[b]);
            snprintf(what, sizeof what, "header float at offset %zu = %g", f32_off[j],
                     (double)bad[b]);
            expect_decode(w, len, FRAME_E_NONFINITE, what);
        }
    static const double dbad[3] = {NAN, INFINITY, -INFINITY};
    for (int b = 0; b < 3; b++) {
        memcpy(w, buf, len);
        memcpy(w + 24, &dbad[b], 8);
        snprintf(what, sizeof what, "time = %g", dbad[b]);
        expect_decode(w, len, FRAME_E_NONFINITE, what);
        frame *m = make_frame(1);
        m->hdr.time = dbad[b];
        uint32_t bn = 0;
        CHECK(frame_validate(m, &bn) == FRAME_E_NONFINITE && bn == UINT32_MAX,
              "validate time=%g: expected NONFINITE with bad_node UINT32_MAX, got bad_node %u",
              dbad[b], bn);
        frame_destroy(m);
    }

    /* Every node, every field, and the attribute. */
    for (int i = 0; i < N; i++)
        for (int fld = 0; fld < 5; fld++)
            for (int b = 0; b < 3; b++) {
                size_t off = fld < 4 ? FRAME_HEADER_SIZE + 16 * (size_t)i + 4 * (size_t)fld
                                     : FRAME_HEADER_SIZE + 16 * N + 4 * (size_t)i;
                memcpy(w, buf, len);
                put_f32(w, off, bad[b]);
                snprintf(what, sizeof what, "node %d field %d = %g", i, fld, (double)bad[b]);
                expect_decode(w, len, FRAME_E_NONFINITE, what);

                frame *m = make_frame(1);
                float *p = fld < 4 ? &m->nodes[i].x + fld : &m->attr[i];
                *p = bad[b];
                uint32_t bn = UINT32_MAX;
                int rc = frame_validate(m, &bn);
                CHECK(rc == FRAME_E_NONFINITE && bn == (uint32_t)i,
                      "validate %s: expected NONFINITE at node %d, got %s at %u", what, i,
                      frame_strerror(rc), bn);
                frame_destroy(m);
            }
    /* An attribute is only looked at when the flag says it is there. */
    frame *m = make_frame(0);
    m->attr[0] = NAN;
    CHECK(frame_validate(m, NULL) == 0, "NaN in an absent attribute array rejected");
    frame_destroy(m);
    frame_destroy(f);
}

static void test_counts(void)
{
    frame *f = make_frame(1);
    unsigned char buf[2048], w[2048];
    memset(w, 0, sizeof w);
    size_t len = encode(f, buf, sizeof buf);

    memcpy(w, buf, len);
    put_u32(w, 32, N + 1);
    expect_decode(w, len, FRAME_E_SHORT, "node_count one beyond the bytes");
    put_u32(w, 32, FRAME_MAX_NODES + 1);
    expect_decode(w, len, FRAME_E_COUNT, "node_count beyond FRAME_MAX_NODES");
    put_u32(w, 32, UINT32_MAX);
    expect_decode(w, len, FRAME_E_COUNT, "node_count UINT32_MAX");
    for (size_t cut = 0; cut < len; cut++) {
        int want = FRAME_E_SHORT;
        frame *d = frame_create(1);
        int rc = frame_decode(d, buf, cut);
        CHECK(rc == want, "truncated to %zu bytes: expected SHORT, got %s", cut,
              frame_strerror(rc));
        frame_destroy(d);
    }
    /* Trailing bytes. */
    memcpy(w, buf, len);
    w[len] = 0;
    expect_decode(w, len + 1, FRAME_E_LONG, "one trailing byte");
    expect_decode(w, len + 4, FRAME_E_LONG, "four trailing bytes (an attr array without flag)");
    /* Dropping the attribute flag leaves the attr array as trailing bytes. */
    memcpy(w, buf, len);
    uint16_t flags = 0;
    memcpy(w + 6, &flags, 2);
    expect_decode(w, len, FRAME_E_LONG, "attr bytes present without FRAME_FLAG_ATTR");

    /* In memory: a count beyond the arrays' capacity. */
    frame *m = make_frame(0);
    m->hdr.node_count = m->capacity + 1;
    CHECK(frame_validate(m, NULL) == FRAME_E_COUNT, "count beyond capacity: expected COUNT, got %s",
          frame_strerror(frame_validate(m, NULL)));
    frame_destroy(m);
    frame_destroy(f);
}

static void test_params(void)
{
    frame *f = make_frame(1);
    unsigned char buf[2048], w[2048];
    size_t len = encode(f, buf, sizeof buf);
    char what[128];

    /* Radii: node radius and default radius, zero and negative. */
    static const float rbad[3] = {0.0f, -0.0f, -0.5f};
    for (int i = 0; i < N; i++)
        for (int b = 0; b < 3; b++) {
            memcpy(w, buf, len);
            put_f32(w, FRAME_HEADER_SIZE + 16 * (size_t)i + 12, rbad[b]);
            snprintf(what, sizeof what, "node %d radius %g", i, (double)rbad[b]);
            expect_decode(w, len, FRAME_E_RADIUS, what);
            frame *m = make_frame(1);
            m->nodes[i].r = rbad[b];
            uint32_t bn = UINT32_MAX;
            CHECK(frame_validate(m, &bn) == FRAME_E_RADIUS && bn == (uint32_t)i,
                  "validate %s: expected RADIUS at %d, got %u", what, i, bn);
            frame_destroy(m);
        }
    for (int b = 0; b < 3; b++) {
        memcpy(w, buf, len);
        put_f32(w, 44, rbad[b]);
        snprintf(what, sizeof what, "default radius %g", (double)rbad[b]);
        expect_decode(w, len, FRAME_E_RADIUS, what);
    }
    /* Threshold: 0 < T < s. */
    static const float tbad[4] = {0.0f, -0.3f, 1.0f, 1.5f};
    for (int b = 0; b < 4; b++) {
        memcpy(w, buf, len);
        put_f32(w, 40, tbad[b]);
        snprintf(what, sizeof what, "threshold %g with strength 1", (double)tbad[b]);
        expect_decode(w, len, FRAME_E_PARAM, what);
    }
    memcpy(w, buf, len);
    put_f32(w, 72, 0.0f);
    expect_decode(w, len, FRAME_E_PARAM, "strength 0");
    memcpy(w, buf, len);
    put_f32(w, 72, 0.2f);
    expect_decode(w, len, FRAME_E_PARAM, "strength below the threshold");
    memcpy(w, buf, len);
    put_f32(w, 72, 2.0f);
    expect_decode(w, len, 0, "strength 2 with threshold 0.3 (valid)");
    /* Bounds min > max on each axis. */
    for (int a = 0; a < 3; a++) {
        memcpy(w, buf, len);
        put_f32(w, 48 + 4 * (size_t)a, 10.0f);
        snprintf(what, sizeof what, "bounds_min[%d] > bounds_max", a);
        expect_decode(w, len, FRAME_E_PARAM, what);
    }
    /* Unknown flags and attribute kinds. */
    memcpy(w, buf, len);
    uint16_t flags = FRAME_FLAG_ATTR | 0x8000;
    memcpy(w + 6, &flags, 2);
    expect_decode(w, len, FRAME_E_PARAM, "unknown flag bit");
    memcpy(w, buf, len);
    put_u32(w, 36, FRAME_ATTR_PRESSURE + 1);
    expect_decode(w, len, FRAME_E_PARAM, "unknown attr kind");
    /* Magic and version. */
    for (int i = 0; i < 4; i++) {
        memcpy(w, buf, len);
        w[i] ^= 0x20;
        snprintf(what, sizeof what, "magic byte %d changed", i);
        expect_decode(w, len, FRAME_E_MAGIC, what);
    }
    static const uint16_t vbad[3] = {0, FRAME_VERSION + 1, 0xffff};
    for (int b = 0; b < 3; b++) {
        memcpy(w, buf, len);
        memcpy(w + 4, &vbad[b], 2);
        snprintf(what, sizeof what, "version %u", vbad[b]);
        expect_decode(w, len, FRAME_E_VERSION, what);
    }
    frame_destroy(f);
}

static void test_empty(void)
{
    frame *f = frame_create(0);
    unsigned char buf[FRAME_HEADER_SIZE];
    size_t len = encode(f, buf, sizeof buf);
    CHECK(len == FRAME_HEADER_SIZE, "empty frame: expected %d bytes, got %zu", FRAME_HEADER_SIZE,
          len);
    expect_decode(buf, len, 0, "a frame with no nodes");
    frame_destroy(f);
    frame_destroy(NULL);
}

int main(void)
{
    test_round_trip(1);
    test_round_trip(0);
    test_bounds();
    test_nonfinite();
    test_counts();
    test_params();
    test_empty();
    return test_finish("test_frame");
}
