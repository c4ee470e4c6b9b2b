/* dump_test_util.h: a bad frame made inside a dump file for the tests of its readers. The
 * writer validates frames, so a frame that only frame validation can catch is made in the
 * file: a marker float becomes a NaN and its record's CRC is recomputed. */
#ifndef BLOBCAST_TESTS_DUMP_TEST_UTIL_H
#define BLOBCAST_TESTS_DUMP_TEST_UTIL_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

/* Replaces the last occurrence of marker in the dump at path by a NaN and rewrites the CRC
 * of the frame record ("BCFR") holding it. 0, or -1 when the file cannot be read or written
 * or holds no marker inside a frame record. */
static inline int dt_dump_poison(const char *path, float marker)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return -1;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    rewind(fp);
    size_t len = n > 0 ? (size_t)n : 0, at = 0, fr = 0;
    unsigned char *b = malloc(len ? len : 1);
    int ok = len && fread(b, 1, len, fp) == len;
    fclose(fp);
    for (size_t i = 0; ok && i + 4 <= len; i++)
        if (memcmp(b + i, &marker, 4) == 0)
            at = i;
    for (size_t i = at; at && i > 9; i--)
        if (memcmp(b + i, "BCFR", 4) == 0) {
            fr = i;
            break;
        }
    ok = ok && at && fr;
    if (ok) {
        uint64_t plen;
        float nan_f = NAN;
        memcpy(&plen, b + fr - 8, 8);
        memcpy(b + at, &nan_f, 4);
        uint32_t crc =
            (uint32_t)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)b + fr - 9, (uInt)(9 + plen));
        memcpy(b + fr + plen, &crc, 4);
        fp = fopen(path, "wb");
        ok = fp && fwrite(b, 1, len, fp) == len;
        if (fp)
            ok = fclose(fp) == 0 && ok;
    }
    free(b);
    return ok ? 0 : -1;
}

#endif
