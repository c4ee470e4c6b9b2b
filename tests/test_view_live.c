/* test_view_live.c: what the viewer's window allows itself (render/view/view_live.c).
 *
 * Key M cycles the sums exact -> knn -> ambient -> brute -> exact, but a window must not
 * freeze: brute force is skipped beyond VIEW_BRUTE_MAX_NODES nodes and knn and ambient beyond
 * VIEW_APPROX_MAX_NODES, each skip named in the note. Exact is never skipped, so the cycle
 * always lands somewhere. No GL.
 */
#include "check.h"
#include "view.h"

#include <string.h>

static void expect_next(rc_sum cur, uint32_t nodes, rc_sum want, const char *note_has)
{
    char note[256];
    rc_sum got = view_sum_next(cur, nodes, note, sizeof note);
    CHECK(got == want, "from sum %d with %u nodes: expected sum %d, got %d (note '%s')", (int)cur,
          nodes, (int)want, (int)got, note);
    if (note_has)
        CHECK(strstr(note, note_has) != NULL,
              "from sum %d with %u nodes: expected a note naming "
              "'%s', got '%s'",
              (int)cur, nodes, note_has, note);
    else
        CHECK(note[0] == '\0', "from sum %d with %u nodes: expected no note, got '%s'", (int)cur,
              nodes, note);
}

int main(void)
{
    /* a small scene: the whole cycle */
    expect_next(RC_SUM_EXACT, 100, RC_SUM_KNN, NULL);
    expect_next(RC_SUM_KNN, 100, RC_SUM_AMBIENT, NULL);
    expect_next(RC_SUM_AMBIENT, 100, RC_SUM_BRUTE, NULL);
    expect_next(RC_SUM_BRUTE, 100, RC_SUM_EXACT, NULL);
    /* at the limits, still offered */
    expect_next(RC_SUM_AMBIENT, VIEW_BRUTE_MAX_NODES, RC_SUM_BRUTE, NULL);
    expect_next(RC_SUM_EXACT, VIEW_APPROX_MAX_NODES, RC_SUM_KNN, NULL);
    /* the 10k dam break: brute force skipped, back to exact */
    expect_next(RC_SUM_AMBIENT, 9826, RC_SUM_EXACT, "brute skipped (9826 nodes");
    expect_next(RC_SUM_EXACT, 9826, RC_SUM_KNN, NULL);
    /* 100k: everything but exact skipped, the key stays on exact and says so */
    expect_next(RC_SUM_EXACT, 100000, RC_SUM_EXACT, "knn skipped");
    expect_next(RC_SUM_EXACT, 100000, RC_SUM_EXACT, "brute skipped");
    /* a tiny note buffer is never overrun, and cap 0 is allowed */
    char small[8];
    memset(small, 'x', sizeof small);
    rc_sum got = view_sum_next(RC_SUM_EXACT, 100000, small, sizeof small);
    CHECK(got == RC_SUM_EXACT && memchr(small, '\0', sizeof small) != NULL,
          "an 8-byte note: expected exact and a terminated note, got sum %d", (int)got);
    CHECK(view_sum_next(RC_SUM_KNN, 100, NULL, 0) == RC_SUM_AMBIENT, "cap 0: expected ambient");
    CHECK(view_sum_limit(RC_SUM_EXACT) == UINT32_MAX, "exact has no limit");
    return test_finish("test_view_live");
}
