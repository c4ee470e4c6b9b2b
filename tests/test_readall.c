/* test_readall.c: bc_read_all (common/base/readall.h), which the scene and node-file loaders read
 * their files with: every byte comes back in order with a NUL after it, whatever the size
 * hint says (none, exact, too small, far too large), around the sizes where the buffer grows,
 * and a stream of more than max bytes is refused with -EFBIG, exactly at max + 1. */
#include "check.h"
#include "readall.h"

#include <errno.h>
#include <stdint.h>
#include <string.h>

/* A temporary stream holding n bytes of a fixed pseudo-random pattern. */
static FILE *stream_of(size_t n, unsigned char *want)
{
    FILE *f = tmpfile();
    uint32_t x = 2463534242u;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        want[i] = (unsigned char)x;
    }
    if (f && n && fwrite(want, 1, n, f) != n) {
        fclose(f);
        return NULL;
    }
    if (f)
        rewind(f);
    return f;
}

int main(void)
{
    static const size_t sizes[] = {0, 1, 2, 4094, 4095, 4096, 4097, 8191, 8193, 100000};
    static unsigned char want[100000];
    for (size_t si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        size_t n = sizes[si];
        const size_t hints[] = {0, n, n / 2, n + 1, (size_t)1 << 40};
        const size_t maxes[] = {n, n + 1, (size_t)1 << 33, n ? n - 1 : 0};
        for (size_t hi = 0; hi < sizeof hints / sizeof hints[0]; hi++)
            for (size_t mi = 0; mi < sizeof maxes / sizeof maxes[0]; mi++) {
                size_t max = maxes[mi];
                FILE *f = stream_of(n, want);
                CHECK(f != NULL, "a temporary file of %zu bytes", n);
                if (!f)
                    continue;
                char *buf = (char *)1;
                size_t len = 99;
                int rc = bc_read_all(f, hints[hi], max, &buf, &len);
                fclose(f);
                if (n > max) {
                    CHECK(rc == -EFBIG && buf == NULL,
                          "%zu bytes, max %zu, hint %zu: expected -EFBIG and no buffer, got %d", n,
                          max, hints[hi], rc);
                } else {
                    CHECK(rc == 0 && len == n,
                          "%zu bytes, max %zu, hint %zu: expected 0 and %zu bytes, got %d and "
                          "%zu",
                          n, max, hints[hi], n, rc, len);
                    if (rc == 0 && len == n) {
                        CHECK(memcmp(buf, want, n) == 0, "%zu bytes: the content differs", n);
                        CHECK(buf[n] == '\0', "%zu bytes: no NUL after the last byte", n);
                    }
                }
                if (rc == 0)
                    free(buf);
            }
    }
    return test_finish("test_readall");
}
