/* validate_spheric.h: blobcast-bench-validate --only spheric2, SPHERIC Test 2 (the MARIN dam
 * break against a box, Kleefsman et al. 2005) against its measured water heights H1-H4 and
 * pressures P1-P8 (bench/spheric_test2_experiment.dat). validate_spheric.c;
 * docs/validation-spheric2.md. */
#ifndef BLOBCAST_BENCH_VALIDATE_SPHERIC_H
#define BLOBCAST_BENCH_VALIDATE_SPHERIC_H

#include "sph.h"

#include <stdint.h>
#include <stdio.h>

typedef struct spheric2_opts {
    const char *out_dir;   /* CSVs, the summary and the chart go here */
    const char *data_path; /* the experiment's time histories */
    const uint32_t *counts;
    int ncounts;   /* fluid particle counts, coarse first */
    double t_end;  /* simulated seconds (6 for the full record) */
    int reuse;     /* 1: a resolution whose CSV exists is read, not run again */
    FILE *summary; /* also gets every line printed (may be NULL) */
    /* The study's knobs (--delta, --wall-rules ...; NULL = the scene's defaults). */
    void (*tweak)(sph_world_def *def, void *ctx);
    void *tweak_ctx;
    float probe_offset; /* the pressure sensors' point this many spacings off the face; 0 = 1/2 */
    float sound_factor; /* c times this (the start's densities rescaled to match); 0 = 1 */
    uint64_t seed;      /* the start's jitter (sph_scene_opts.seed); 0 = 1 */
} spheric2_opts;

/* Runs (or reads) each resolution, compares, writes the chart. 0, or 1 (message printed). */
int spheric2_section(const spheric2_opts *o);

#endif
