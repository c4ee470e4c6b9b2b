/* xalloc.h: the one allocator wrapper. Out of memory aborts here, with a message, so that
 * callers need not check. Sizes are checked for overflow. */
#ifndef BLOBCAST_XALLOC_H
#define BLOBCAST_XALLOC_H

#include <stddef.h>
#include <stdint.h>

void *xmalloc(size_t n);
void *xcalloc(size_t count, size_t size);
void *xrealloc(void *p, size_t n);
/* xmalloc(count * size) with the product checked for overflow. */
void *xmalloc_array(size_t count, size_t size);
void *xrealloc_array(void *p, size_t count, size_t size);
char *xstrdup(const char *s);

/* The capacity an array growing to hold need elements should take: cap doubled (from first
 * when cap is 0) until it reaches need, capped at UINT32_MAX. */
static inline uint32_t xgrow_capacity(uint32_t cap, uint32_t need, uint32_t first)
{
    if (cap == 0)
        cap = first ? first : 1;
    while (cap < need)
        cap = cap > UINT32_MAX / 2 ? UINT32_MAX : cap * 2;
    return cap;
}

#endif
