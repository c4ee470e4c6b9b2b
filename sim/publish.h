/* publish.h: frames from the simulator to a ring and/or a dump.
 *
 * A publisher owns an optional ring writer (common/ring/ring.h), an optional dump writer
 * (common/files/dump.h) and one frame buffer. sph_publisher_publish fills the frame from the world,
 * validates it (frame_validate) and only then encodes it once and hands the bytes to both;
 * a frame that fails validation is counted as rejected and published nowhere.
 *
 * Errors: 0, -errno (a dump write that failed, e.g. -ENOSPC), or a negative code from
 * frame, ring or dump (sph_publisher_strerror names each). Threads: one caller (which may
 * hand the work to the publisher's own thread, sph_publisher_set_thread).
 */
#ifndef BLOBCAST_SIM_PUBLISH_H
#define BLOBCAST_SIM_PUBLISH_H

#include "sph.h"

#include <aniso.h>
#include <dump.h>
#include <ring.h>

typedef struct sph_publisher sph_publisher;

/* ring_name NULL: no ring; record_path NULL: no dump. meta describes the run for the dump. */
int sph_publisher_create(sph_publisher **out, const char *ring_name, const char *record_path,
                         const dump_meta *meta, uint32_t max_nodes);
/* The per-node arrays the frames carry (SPH_FIELD_* bits of frame_fill.h; all three by
 * default); call before the first publish. */
void sph_publisher_set_fields(sph_publisher *p, uint32_t fields);
/* The anisotropic kernels' parameters (copied; aniso_params_default with the world's thread
 * count until set), and what the last frame's computation did. */
void sph_publisher_set_aniso(sph_publisher *p, const aniso_params *ap);
aniso_stats sph_publisher_aniso_stats(const sph_publisher *p);
/* Publishes the world's static scene (tank, obstacles) to the ring and the dump: done by
 * the first sph_publisher_publish by itself; exposed for tests. Returns 0 or an error. */
int sph_publisher_publish_scene(sph_publisher *p, const sph_world *w);
/* Returns 0, or a FRAME_E_* code (frame invalid: *bad_node names the node; nothing was
 * published), or a ring / dump error. */
int sph_publisher_publish(sph_publisher *p, const sph_world *w, uint32_t *bad_node);
/* Tells the ring's readers the simulator is working, between frames (ring_writer_heartbeat):
 * the run loop calls it after every step, so that a slow run (seconds between frames) is not
 * taken for a stopped one. NULL, or no ring, is a no-op. */
void sph_publisher_heartbeat(sph_publisher *p);
/* As sph_publisher_create; on failure *what says which output failed ("ring" or
 * "recording"), for the message. */
int sph_publisher_open(sph_publisher **out, const char *ring_name, const char *record_path,
                       const dump_meta *meta, uint32_t max_nodes, const char **what);
/* From now on, frames are filled and sent on a second thread (publish.c's opening comment):
 * sph_publisher_publish copies the state and returns, and reports the previous frame's
 * outcome (an error there: this frame is not published). Returns 0 or -errno (the thread
 * could not start; the publisher stays as it was). */
int sph_publisher_set_thread(sph_publisher *p);
/* Waits for the frame in flight, if any, and returns its outcome (0 without the thread);
 * *bad_node as sph_publisher_publish's. Call before reading the counts below. */
int sph_publisher_flush(sph_publisher *p, uint32_t *bad_node);
/* The step of the frame whose error the last publish or flush returned (with the thread, an
 * earlier frame's). */
uint64_t sph_publisher_failed_step(const sph_publisher *p);
uint64_t sph_publisher_published(const sph_publisher *p);
uint64_t sph_publisher_rejected(const sph_publisher *p);
/* Closes the dump (writing its index) and destroys the ring. Returns the dump's close status.
 * NULL is a no-op returning 0. */
int sph_publisher_close(sph_publisher *p);
const char *sph_publisher_strerror(int err);
/* Whether err is a frame validation error (the frame was refused, nothing published). */
int sph_publisher_frame_error(int err);

#endif
