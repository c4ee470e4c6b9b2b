/* file_util.h: whole-file reads for tests of binary formats (dumps). */
#ifndef BLOBCAST_TESTS_FILE_UTIL_H
#define BLOBCAST_TESTS_FILE_UTIL_H

#include <stdio.h>
#include <stdlib.h>

/* The bytes of path (malloc'd, *len of them), or NULL when it cannot be opened. */
static inline unsigned char *tf_slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *b = malloc(n > 0 ? (size_t)n : 1);
    size_t got = fread(b, 1, n > 0 ? (size_t)n : 0, fp);
    fclose(fp);
    *len = got;
    return b;
}

#endif
