/* readall.h: a whole stream into memory, for the parsers that take their input at once (scene
 * files, node files). What is read is what is there: a size from fstat is only a hint, since
 * a file may grow or shrink while it is read. */
#ifndef BLOBCAST_READALL_H
#define BLOBCAST_READALL_H

#include <stddef.h>
#include <stdio.h>

/* Reads fp to its end into a xmalloc'd buffer *buf with a NUL after the last byte (*len
 * counts the bytes before it; the caller frees *buf). hint is the expected size (0: unknown).
 * Returns 0; -EFBIG when the stream holds more than max bytes, or -EIO on a read error (then
 * *buf is NULL). fp stays open. */
int bc_read_all(FILE *fp, size_t hint, size_t max, char **buf, size_t *len);

#endif
