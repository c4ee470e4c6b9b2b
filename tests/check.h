/* check.h: the tiny test harness every test source uses.
 *
 * CHECK(cond, fmt, ...) prints what was expected and what was got, and counts a failure.
 * CHECK_NEAR(a, b, tol) compares doubles. TEST_MAIN ends with the plain summary line and
 * the exit status ctest reads: 0 pass, 1 fail, 77 skip (test_skip()). */
#ifndef BLOBCAST_TESTS_CHECK_H
#define BLOBCAST_TESTS_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int check_failures;
static int check_count;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        check_count++;                                                                             \
        if (!(cond)) {                                                                             \
            check_failures++;                                                                      \
            fprintf(stderr, "%s:%d: FAIL: %s: ", __FILE__, __LINE__, #cond);                       \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double check_a_ = (a), check_b_ = (b);                                                     \
        CHECK(fabs(check_a_ - check_b_) <= (tol), "expected %s = %.9g, got %.9g (tol %g)", #a,     \
              check_b_, check_a_, (double)(tol));                                                  \
    } while (0)

static inline void test_skip(const char *why)
{
    printf("SKIP: %s\n", why);
    exit(77);
}

static inline int test_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    return check_failures ? 1 : 0;
}

#endif
