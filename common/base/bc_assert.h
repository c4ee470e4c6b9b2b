/* bc_assert.h: always-on checks for invariants that cannot fail unless the program itself is
 * wrong (ring indices in range, list bounds, frame sizes matching their counts). They stay
 * in release builds, as SQLite's and Redis's do: a broken invariant stops the program at
 * the place it broke, with the file, line and condition, instead of corrupting memory or an
 * image later. Input from files, shared memory or the command line is never checked with
 * these: that is validated and reported as an error. */
#ifndef BLOBCAST_BC_ASSERT_H
#define BLOBCAST_BC_ASSERT_H

#include <stdio.h>
#include <stdlib.h>

#define BC_ASSERT(cond)                                                                            \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: %s: invariant failed: %s\n", __FILE__, __LINE__, __func__,     \
                    #cond);                                                                        \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

#endif
