/* readall.c: a whole stream into memory (readall.h). */
#include "readall.h"

#include "xalloc.h"

#include <errno.h>
#include <stdlib.h>

int bc_read_all(FILE *fp, size_t hint, size_t max, char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    /* Room for max bytes, one more to see that there are more, and the NUL. */
    const size_t most = max + 2;
    size_t cap = hint > 0 && hint < most - 1 ? hint + 1 : 4096, n = 0;
    if (cap > most)
        cap = most;
    char *buf = xmalloc(cap);
    for (;;) {
        if (n + 1 >= cap) {
            cap = cap > most / 2 ? most : 2 * cap;
            buf = xrealloc(buf, cap);
        }
        size_t got = fread(buf + n, 1, cap - n - 1, fp);
        n += got;
        if (n > max) {
            free(buf);
            return -EFBIG;
        }
        if (got == 0)
            break;
    }
    if (ferror(fp)) {
        free(buf);
        return -EIO;
    }
    buf[n] = '\0';
    *out = buf;
    *len = n;
    return 0;
}
