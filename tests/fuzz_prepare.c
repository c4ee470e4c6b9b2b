/* fuzz_prepare: libFuzzer target for a frame's CPU preparation in the viewer: the scene's
 * nodes, the term lists' count before they are built (core_nodeset_list_entries, which decides
 * whether a frame fits --max-memory) and the exact lists themselves (rc_lists_build).
 *
 * The input is read as nodes, 5 bytes each, on a coarse grid so that dense and coincident
 * nodes are common: x, y, z = (b - 128) / 8, R = 2^((b - 128) / 8) (from 2^-16 to 2^16:
 * radii huge beside the spacing), strength 1 + b / 64; the first byte picks the field and T.
 * Whatever the nodes: no crash, no leak, no undefined behaviour; the count never comes out
 * below the lists built (so a frame it lets through cannot need more), with a limit just
 * below them it says they do not fit; every list starts with its own node and holds every
 * node whose support reaches the node's ball. Built only with BLOBCAST_FUZZ=ON. */
#include "rc_lists.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define FP_MAX_NODES 300

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    core_nodeset *s = core_nodeset_create();
    s->field = (data[0] & 1) ? CORE_FIELD_CLASSIC : CORE_FIELD_BOUNDED;
    s->threshold = 0.05f + 0.1f * (float)((data[0] >> 1) & 7);
    for (size_t o = 1; o + 5 <= size && s->count < FP_MAX_NODES; o += 5) {
        const uint8_t *b = data + o;
        core_nodeset_add(s, (float)(b[0] - 128) / 8.0f, (float)(b[1] - 128) / 8.0f,
                         (float)(b[2] - 128) / 8.0f, exp2f((float)(b[3] - 128) / 8.0f),
                         1.0f + (float)b[4] / 64.0f, 0.0f);
    }
    uint32_t n = s->count;
    uint64_t entries = 0;
    if (core_nodeset_list_entries(s, UINT64_MAX, NULL, &entries) != 0)
        abort();
    float *ball = malloc((n ? n : 1) * sizeof *ball);
    rc_ball_radii(s, ball);
    rc_lists l;
    memset(&l, 0, sizeof l);
    if (rc_lists_build(&l, s->nodes, ball, n) != 0)
        abort();
    if (l.entries > entries) /* the count let through lists larger than it said */
        abort();
    uint64_t again = 0;
    if (l.entries > 0 && core_nodeset_list_entries(s, l.entries - 1, NULL, &again) != 1)
        abort();
    for (uint32_t i = 0; i < n; i++) {
        uint32_t off = l.range[2 * i], cnt = l.range[2 * i + 1];
        if (cnt == 0 || (size_t)off + cnt > l.index_count || l.index[off] != i)
            abort();
        for (uint32_t j = 0; j < n; j++) {
            const core_node *a = &s->nodes[i], *c = &s->nodes[j];
            double dx = (double)c->x - a->x, dy = (double)c->y - a->y, dz = (double)c->z - a->z;
            double reach = (double)ball[i] + c->r;
            if (j == i || dx * dx + dy * dy + dz * dz >= 0.999 * reach * reach)
                continue; /* only the neighbours well inside the reach must be listed */
            uint32_t k = 1;
            while (k < cnt && l.index[off + k] != j)
                k++;
            if (k == cnt)
                abort();
        }
    }
    rc_lists_free(&l);
    free(ball);
    core_nodeset_destroy(s);
    return 0;
}
