/* xalloc.h: the one allocator wrapper. Out of memory aborts here, with a message, so that
 * callers need not check. Sizes are checked for overflow. */
#ifndef BLOBCAST_XALLOC_H
#define BLOBCAST_XALLOC_H

#include <stddef.h>

void *xmalloc(size_t n);
void *xcalloc(size_t count, size_t size);
void *xrealloc(void *p, size_t n);
/* xmalloc(count * size) with the product checked for overflow. */
void *xmalloc_array(size_t count, size_t size);
void *xrealloc_array(void *p, size_t count, size_t size);
char *xstrdup(const char *s);

#endif
