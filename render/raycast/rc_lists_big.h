/* rc_lists_big.h: which supports the lists' fill (rc_lists.c) takes apart from the rest,
 * static inline for that file alone. Not an API: included by rc_lists.c only.
 *
 * A frame's R are not all alike: on the simulator's 10k dam-break frames with their kernels
 * most nodes have R near 0.03, a tail reaches 0.074 (sparse nodes, whose kernels are scaled
 * up). The fill's window is ball + the largest R of the nodes it scans, so the few largest
 * go to a grid of their own and the rest are scanned with their own largest R. */
#ifndef BLOBCAST_RC_LISTS_BIG_H
#define BLOBCAST_RC_LISTS_BIG_H

#include "nodeset.h"

#include <math.h>
#include <stdint.h>

/* The big supports (lists_rsmall): at most about 1 / RC_LISTS_BIG_SHARE of the nodes, by a
 * histogram of RC_LISTS_BINS bins, and only where the common nodes' largest R is at most
 * RC_LISTS_BIG_GAIN of the frame's. */
#define RC_LISTS_BIG_SHARE 256
#define RC_LISTS_BINS 64
#define RC_LISTS_BIG_GAIN 0.85f

/* The common nodes' largest support: rmax, or below it when a few nodes (at most about
 * n / RC_LISTS_BIG_SHARE, by a histogram of R in RC_LISTS_BINS bins of [0, rmax]) have a
 * support much larger than the rest; those (R > the returned radius) go to their own grid.
 * NaN and non-positive R count as common (a NaN R fails every test anyway). */
static inline float lists_rsmall(const core_node *nodes, uint32_t n, float rmax)
{
    if (n < RC_LISTS_BIG_SHARE || !(rmax > 0.0f) || !isfinite(rmax))
        return rmax;
    uint32_t hist[RC_LISTS_BINS] = {0};
    for (uint32_t i = 0; i < n; i++) {
        float r = nodes[i].r;
        if (r > 0.0f) { /* NaN too is in no list (its test fails): left out */
            int b = (int)(r / rmax * RC_LISTS_BINS);
            hist[b < RC_LISTS_BINS ? b : RC_LISTS_BINS - 1]++;
        }
    }
    uint32_t above = 0, k = RC_LISTS_BINS;
    while (k > 0 && above + hist[k - 1] <= n / RC_LISTS_BIG_SHARE)
        above += hist[--k];
    float rs = rmax * (float)k / RC_LISTS_BINS;
    return rs <= RC_LISTS_BIG_GAIN * rmax ? rs : rmax;
}

#endif
