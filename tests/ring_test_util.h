/* ring_test_util.h: what the ring tests share: self-checking payloads, names, clocks.
 *
 * A test payload is [u64 seq][u64 len][u64 salt][bytes...][u32 crc32 of all before it].
 * The bytes come from a generator seeded by (seq, salt), so a copy that mixes two frames
 * (the torn read the ring must never return) fails the CRC, and a frame returned under the
 * wrong sequence number fails the seq check. */
#ifndef BLOBCAST_TESTS_RING_TEST_UTIL_H
#define BLOBCAST_TESTS_RING_TEST_UTIL_H

#include "bc_clock.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#define TP_HEAD 24u
#define TP_MIN (TP_HEAD + 4u)

static inline uint64_t tp_now_ns(void)
{
    return bc_clock_ns(CLOCK_MONOTONIC);
}

static inline uint64_t tp_mix(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
}

/* Fills len (>= TP_MIN) bytes at p as the payload of frame seq. */
static inline void tp_fill(void *p, size_t len, uint64_t seq, uint64_t salt)
{
    uint8_t *b = p;
    uint64_t l64 = len;
    memcpy(b, &seq, 8);
    memcpy(b + 8, &l64, 8);
    memcpy(b + 16, &salt, 8);
    uint64_t x = tp_mix(seq * 0x9e3779b97f4a7c15ull ^ salt);
    size_t body = len - TP_MIN, i = 0;
    for (; i + 8 <= body; i += 8) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        memcpy(b + TP_HEAD + i, &x, 8);
    }
    for (; i < body; i++)
        b[TP_HEAD + i] = (uint8_t)(seq + i);
    uint32_t crc = (uint32_t)crc32(0L, b, (uInt)(len - 4));
    memcpy(b + len - 4, &crc, 4);
}

/* 0 when the len bytes at p are an intact payload of frame seq, else a short reason. */
static inline const char *tp_check(const void *p, size_t len, uint64_t seq)
{
    const uint8_t *b = p;
    if (len < TP_MIN)
        return "shorter than a test payload";
    uint64_t s, l;
    memcpy(&s, b, 8);
    memcpy(&l, b + 8, 8);
    uint32_t crc, want = (uint32_t)crc32(0L, b, (uInt)(len - 4));
    memcpy(&crc, b + len - 4, 4);
    if (crc != want)
        return "crc mismatch (torn or corrupt)";
    if (l != len)
        return "length field differs from the returned length";
    if (s != seq)
        return "sequence field differs from the returned seq";
    return NULL;
}

/* Memory that survives fork and is shared with the children. */
static inline void *tp_shared(size_t n)
{
    void *p = mmap(NULL, n, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) {
        perror("mmap");
        _exit(1);
    }
    memset(p, 0, n);
    return p;
}

static inline void tp_sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

#endif
