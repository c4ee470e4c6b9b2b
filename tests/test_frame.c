/* test_frame: the frame wire form round-trips, and validation rejects every kind of bad
 * field (frame.h lists them), on the wire (frame_decode) and in memory (frame_validate). */
#include "check.h"
#include "frame.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>

#define N 7

/* Where the arrays of make_frame(1) lie: velocity (3) then density (1). */
#define VEL_DESC (FRAME_HEADER_SIZE + 16 * N)
#define VEL_VALUES (VEL_DESC + FRAME_ARRAY_DESC_SIZE)
#define RHO_DESC (VEL_VALUES + 12 * N)
#define RHO_VALUES (RHO_DESC + FRAME_ARRAY_DESC_SIZE)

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
    float *vel = NULL, *rho = NULL;
    if (with_attr) {
        CHECK(frame_array_add(f, "velocity", "m/s", 3, &vel) == 0, "add velocity refused");
        CHECK(frame_array_add(f, "density", "kg/m^3", 1, &rho) == 0, "add density refused");
    }
    for (int i = 0; i < N; i++) {
        f->nodes[i] =
            (frame_node){0.1f * (float)i, -0.05f * (float)i, 0.5f, 0.2f + 0.01f * (float)i};
        if (with_attr) {
            vel[3 * i] = 3.0f * (float)i;
            vel[3 * i + 1] = 4.0f * (float)i;
            vel[3 * i + 2] = 0.0f;
            rho[i] = 1000.0f + (float)i;
        }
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
    size_t want = with_attr ? frame_wire_size(N, 2, 4) : frame_wire_size(N, 0, 0);
    CHECK(len == want && len == frame_encoded_size(f), "expected wire size %zu, got %zu", want,
          len);
    CHECK(len == (size_t)(FRAME_HEADER_SIZE + 16 * N + (with_attr ? 2 * 48 + 16 * N : 0)),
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
    CHECK(d->hdr.flags == (with_attr ? FRAME_FLAG_ARRAYS : 0), "flags: expected %u, got %u",
          with_attr ? FRAME_FLAG_ARRAYS : 0, d->hdr.flags);
    CHECK(memcmp(d->nodes, f->nodes, N * sizeof *f->nodes) == 0, "nodes differ after decode");
    CHECK(d->array_count == f->array_count, "arrays: expected %u, got %u", f->array_count,
          d->array_count);
    for (uint32_t k = 0; k < f->array_count && k < d->array_count; k++)
        CHECK(!strcmp(d->arrays[k].name, f->arrays[k].name) &&
                  !strcmp(d->arrays[k].unit, f->arrays[k].unit) &&
                  d->arrays[k].components == f->arrays[k].components &&
                  memcmp(d->arrays[k].data, f->arrays[k].data,
                         N * f->arrays[k].components * sizeof(float)) == 0,
              "array %u (%s) differs after decode", k, f->arrays[k].name);
    if (with_attr) {
        float sp[N];
        char unit[FRAME_UNIT_MAX];
        CHECK(frame_quantity(d, "speed", sp, unit) == 0 && sp[2] == 10.0f && !strcmp(unit, "m/s"),
              "speed of node 2: expected |(6,8,0)| = 10 m/s, got %g %s", (double)sp[2], unit);
        CHECK(frame_quantity(d, "velocity[1]", sp, NULL) == 0 && sp[3] == 12.0f,
              "velocity[1] of node 3: expected 12, got %g", (double)sp[3]);
        CHECK(frame_quantity(d, "density", sp, NULL) == 0 && sp[4] == 1004.0f,
              "density of node 4: expected 1004, got %g", (double)sp[4]);
        CHECK(frame_quantity(d, "velocity[3]", sp, NULL) == -ENOENT &&
                  frame_quantity(d, "pressure", sp, NULL) == -ENOENT &&
                  frame_quantity(d, "velocity[", sp, NULL) == -ENOENT,
              "quantities the frame does not have were found");
        char names[4][FRAME_NAME_MAX];
        int nq = frame_quantity_list(d, names, 4);
        CHECK(nq == 2 && !strcmp(names[0], "speed") && !strcmp(names[1], "density"),
              "quantity list: expected speed, density; got %d (%s, %s)", nq, names[0],
              nq > 1 ? names[1] : "");
        frame *c = frame_create(0);
        frame_copy(c, d);
        unsigned char cb[2048];
        size_t lc = encode(c, cb, sizeof cb);
        CHECK(lc == len && memcmp(cb, buf, len) == 0, "frame_copy's encoding differs");
        frame_destroy(c);
    }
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

    /* Every node, every field, and the arrays (velocity's y, density). */
    for (int i = 0; i < N; i++)
        for (int fld = 0; fld < 6; fld++)
            for (int b = 0; b < 3; b++) {
                size_t off = fld < 4    ? FRAME_HEADER_SIZE + 16 * (size_t)i + 4 * (size_t)fld
                             : fld == 4 ? VEL_VALUES + 12 * (size_t)i + 4
                                        : RHO_VALUES + 4 * (size_t)i;
                memcpy(w, buf, len);
                put_f32(w, off, bad[b]);
                snprintf(what, sizeof what, "node %d field %d = %g", i, fld, (double)bad[b]);
                expect_decode(w, len, FRAME_E_NONFINITE, what);

                frame *m = make_frame(1);
                float *p = fld < 4    ? &m->nodes[i].x + fld
                           : fld == 4 ? &m->arrays[0].data[3 * i + 1]
                                      : &m->arrays[1].data[i];
                *p = bad[b];
                uint32_t bn = UINT32_MAX;
                int rc = frame_validate(m, &bn);
                CHECK(rc == FRAME_E_NONFINITE && bn == (uint32_t)i,
                      "validate %s: expected NONFINITE at node %d, got %s at %u", what, i,
                      frame_strerror(rc), bn);
                frame_destroy(m);
            }
    /* Values beyond node_count are not the frame's. */
    frame *m = make_frame(1);
    m->hdr.node_count = N - 1;
    m->arrays[1].data[N - 1] = NAN;
    CHECK(frame_validate(m, NULL) == 0, "NaN beyond node_count rejected");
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
    expect_decode(w, len + 4, FRAME_E_LONG, "four trailing bytes");
    /* The array counts: flag without arrays, arrays without flag, counts off by one. */
    memcpy(w, buf, len);
    uint16_t flags = 0, u16;
    memcpy(w + 6, &flags, 2);
    expect_decode(w, len, FRAME_E_ARRAY, "arrays present without FRAME_FLAG_ARRAYS");
    memcpy(w, buf, len);
    u16 = 1;
    memcpy(w + 36, &u16, 2);
    expect_decode(w, len, FRAME_E_LONG, "array_count 1 where 2 arrays of 4 floats follow");
    memcpy(w, buf, len);
    u16 = 3;
    memcpy(w + 38, &u16, 2);
    expect_decode(w, len, FRAME_E_LONG, "array_floats 3 where 4 follow: lengths disagree");
    memcpy(w, buf, len);
    u16 = 5;
    memcpy(w + 38, &u16, 2);
    expect_decode(w, len, FRAME_E_SHORT, "array_floats 5 where 4 follow");
    memcpy(w, buf, len);
    u16 = FRAME_MAX_ARRAYS + 1;
    memcpy(w + 36, &u16, 2);
    expect_decode(w, len, FRAME_E_ARRAY, "array_count beyond FRAME_MAX_ARRAYS");
    /* Descriptors: a name with a bad character, not NUL-terminated, twice; components. */
    memcpy(w, buf, len);
    w[RHO_DESC] = ' ';
    expect_decode(w, len, FRAME_E_ARRAY, "array name with a space");
    memcpy(w, buf, len);
    memset(w + RHO_DESC, 'a', FRAME_NAME_MAX);
    expect_decode(w, len, FRAME_E_ARRAY, "array name without its NUL");
    memcpy(w, buf, len);
    w[RHO_DESC + 12] = 'x';
    expect_decode(w, len, FRAME_E_ARRAY, "a byte after the name's NUL");
    memcpy(w, buf, len);
    w[RHO_DESC + FRAME_NAME_MAX + 10] = 'x';
    expect_decode(w, len, FRAME_E_ARRAY, "a byte after the unit's NUL");
    memcpy(w, buf, len);
    memcpy(w + RHO_DESC, "velocity", 9);
    expect_decode(w, len, FRAME_E_ARRAY, "two arrays named velocity");
    memcpy(w, buf, len);
    u16 = 0;
    memcpy(w + RHO_DESC + FRAME_NAME_MAX + FRAME_UNIT_MAX, &u16, 2);
    expect_decode(w, len, FRAME_E_ARRAY, "an array of 0 components");
    memcpy(w, buf, len);
    u16 = 1;
    memcpy(w + RHO_DESC + FRAME_NAME_MAX + FRAME_UNIT_MAX + 2, &u16, 2);
    expect_decode(w, len, FRAME_E_ARRAY, "a descriptor flag this version does not know");
    memcpy(w, buf, len);
    w[RHO_DESC + FRAME_NAME_MAX] = '"';
    expect_decode(w, len, FRAME_E_ARRAY, "a unit with a quote");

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
    /* Unknown flags. */
    memcpy(w, buf, len);
    uint16_t flags = FRAME_FLAG_ARRAYS | 0x8000;
    memcpy(w + 6, &flags, 2);
    expect_decode(w, len, FRAME_E_PARAM, "unknown flag bit");
    memcpy(w, buf, len);
    flags = FRAME_FLAG_ARRAYS | FRAME_FLAG_V1_ATTR;
    memcpy(w + 6, &flags, 2);
    expect_decode(w, len, FRAME_E_PARAM, "version 1's attribute flag in a version 2 frame");
    /* Magic and version. */
    for (int i = 0; i < 4; i++) {
        memcpy(w, buf, len);
        w[i] ^= 0x20;
        snprintf(what, sizeof what, "magic byte %d changed", i);
        expect_decode(w, len, FRAME_E_MAGIC, what);
    }
    static const uint16_t vbad[3] = {0, FRAME_VERSION + 1, 0xffff};
    _Static_assert(FRAME_VERSION == 2, "test_v1 below reads version 1 by hand");
    for (int b = 0; b < 3; b++) {
        memcpy(w, buf, len);
        memcpy(w + 4, &vbad[b], 2);
        snprintf(what, sizeof what, "version %u", vbad[b]);
        expect_decode(w, len, FRAME_E_VERSION, what);
    }
    frame_destroy(f);
}

/* A version 1 frame (written by hand, as the old writer laid it out) decodes, its attribute
 * an array named after its kind; a minor of version 2 this reader does not know is read. */
static void test_v1_and_minor(void)
{
    unsigned char w[FRAME_HEADER_SIZE + 20 * 3];
    memset(w, 0, sizeof w);
    uint32_t magic = FRAME_MAGIC, n = 3, kind = FRAME_ATTR_PRESSURE;
    uint16_t ver = 1, flags = FRAME_FLAG_V1_ATTR;
    memcpy(w, &magic, 4);
    memcpy(w + 4, &ver, 2);
    memcpy(w + 6, &flags, 2);
    memcpy(w + 32, &n, 4);
    memcpy(w + 36, &kind, 4);
    put_f32(w, 40, 0.3f);
    put_f32(w, 44, 0.2f);
    put_f32(w, 72, 1.0f);
    for (uint32_t i = 0; i < n; i++) {
        const float nd[4] = {(float)i, 0, 0, 0.2f};
        memcpy(w + FRAME_HEADER_SIZE + 16 * i, nd, 16);
        put_f32(w, FRAME_HEADER_SIZE + 16 * n + 4 * i, 100.0f * (float)i);
    }
    frame *d = frame_create(1);
    int rc = frame_decode(d, w, sizeof w);
    const frame_array *a = rc ? NULL : frame_array_find(d, "pressure");
    CHECK(rc == 0 && d->array_count == 1 && a && a->components == 1 && !strcmp(a->unit, "Pa") &&
              a->data[2] == 200.0f && d->nodes[1].x == 1.0f,
          "version 1 frame with a pressure attribute: rc %s, %u arrays", frame_strerror(rc),
          d->array_count);
    expect_decode(w, sizeof w - 1, FRAME_E_SHORT, "version 1 frame one byte short");
    kind = FRAME_ATTR_PRESSURE + 1;
    memcpy(w + 36, &kind, 4);
    expect_decode(w, sizeof w, FRAME_E_PARAM, "version 1 frame of an unknown attribute kind");
    kind = FRAME_ATTR_NONE;
    memcpy(w + 36, &kind, 4);
    expect_decode(w, sizeof w, FRAME_E_PARAM, "version 1 attribute flag with kind none");
    frame_destroy(d);

    frame *f = make_frame(1);
    unsigned char buf[2048];
    size_t len = encode(f, buf, sizeof buf);
    uint16_t minor = FRAME_MINOR + 7;
    memcpy(buf + 76, &minor, 2);
    expect_decode(buf, len, 0, "a later minor of version 2");
    frame_destroy(f);
}

/* frame_array_add's rules: names, units, component counts, the limits; re-adding keeps. */
static void test_array_rules(void)
{
    frame *f = frame_create(4);
    float *d;
    CHECK(frame_array_add(f, "", "", 1, &d) == FRAME_E_ARRAY, "empty name accepted");
    CHECK(frame_array_add(f, "a b", "", 1, &d) == FRAME_E_ARRAY, "name with a space accepted");
    CHECK(frame_array_add(f, "abcdefghijklmnopqrstuvwx", "", 1, &d) == FRAME_E_ARRAY,
          "24-byte name accepted (23 is the most)");
    CHECK(frame_array_add(f, "Points:0", "m", 1, &d) == 0, "ParaView-style name refused");
    CHECK(frame_array_add(f, "x", "0123456789abcdef", 1, &d) == FRAME_E_ARRAY,
          "16-byte unit accepted");
    CHECK(frame_array_add(f, "x", "", 0, &d) == FRAME_E_ARRAY, "0 components accepted");
    CHECK(frame_array_add(f, "x", "", FRAME_ARRAY_MAX_COMPONENTS + 1, &d) == FRAME_E_ARRAY,
          "too many components accepted");
    CHECK(frame_array_add(f, "t", "", 9, &d) == 0, "9 components refused");
    d[5] = 42.0f;
    float *again;
    CHECK(frame_array_add(f, "t", "Pa", 9, &again) == 0 && again == d && again[5] == 42.0f &&
              f->array_count == 2,
          "re-adding an array of the same shape must keep it and its values");
    frame_reserve(f, 1000);
    const frame_array *t = frame_array_find(f, "t");
    CHECK(t && t->data[5] == 42.0f && !strcmp(t->unit, "Pa"), "frame_reserve lost array values");
    CHECK(frame_array_add(f, "u", "", 9, &d) == 0, "third array refused (floats 1+9+9 = 19)");
    CHECK(frame_array_add(f, "v", "", 9, &d) == FRAME_E_ARRAY,
          "floats beyond FRAME_MAX_ARRAY_FLOATS accepted");
    frame_array_remove(f, "t");
    CHECK(f->array_count == 2 && !frame_array_find(f, "t") && frame_array_find(f, "u"),
          "remove: expected 2 arrays left without t");
    frame_arrays_clear(f);
    for (int k = 0; k < FRAME_MAX_ARRAYS; k++) {
        char name[8];
        snprintf(name, sizeof name, "a%d", k);
        CHECK(frame_array_add(f, name, "", 1, &d) == 0, "array %d of %d refused", k,
              FRAME_MAX_ARRAYS);
    }
    CHECK(frame_array_add(f, "one_more", "", 1, &d) == FRAME_E_ARRAY,
          "an array beyond FRAME_MAX_ARRAYS accepted");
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
    test_v1_and_minor();
    test_array_rules();
    return test_finish("test_frame");
}
