/* view_mesh.c: --mesh-out, the surface of the first frame as a triangle mesh.
 *
 * Marching cubes (the baseline of blobcast_render_core, mcubes.h) over the frame's bounds
 * at --mc-res cells along the longest axis, the field chosen by --field (or a node file's
 * header) and the frame's threshold; PLY or OBJ by the file's extension. Needs no GL: a
 * ring source waits for its first frame up to --timeout.
 */
#include "view.h"

#include "cli.h"
#include "mcubes.h"

#include <string.h>

int view_mesh_run(const view_config *cfg)
{
    view_source *src = NULL;
    if (view_source_open(&src, cfg))
        return CLI_EXIT_RUNTIME;
    rc_scene *scene = rc_scene_create();
    scene->field = cfg->field;
    int status = CLI_EXIT_RUNTIME, got = VIEW_NEXT_NONE;
    double t0 = view_now();
    while (!view_stop && got == VIEW_NEXT_NONE) {
        got = view_source_next(src, scene, NULL, 50);
        if (got == VIEW_NEXT_NONE && view_now() - t0 > cfg->timeout_s) {
            fprintf(stderr, "blobcast-view: --mesh-out: timed out: no frame in %.1f s\n",
                    cfg->timeout_s);
            goto done;
        }
    }
    if (got != VIEW_NEXT_FRAME) {
        if (got == VIEW_NEXT_END)
            fprintf(stderr, "blobcast-view: --mesh-out: the source has no frame\n");
        goto done;
    }
    if (cfg->field_set || cfg->input != VIEW_IN_NODES)
        scene->field = cfg->field;
    rc_mcubes_opts mo = rc_mcubes_opts_default();
    mo.n = cfg->mc_res;
    rc_mesh *m = rc_mesh_create();
    rc_mcubes_stats ms;
    double t1 = view_now();
    int rc = rc_mcubes_extract(scene, &mo, m, &ms);
    double t2 = view_now();
    if (rc) {
        fprintf(stderr, "blobcast-view: --mesh-out: marching cubes failed: %s\n", strerror(-rc));
        rc_mesh_destroy(m);
        goto done;
    }
    size_t n = strlen(cfg->mesh_out);
    rc = strcmp(cfg->mesh_out + n - 4, ".obj") == 0 ? rc_mcubes_write_obj(m, cfg->mesh_out)
                                                    : rc_mcubes_write_ply(m, cfg->mesh_out);
    if (rc) {
        fprintf(stderr, "blobcast-view: cannot write %s: %s\n", cfg->mesh_out, strerror(-rc));
    } else {
        status = CLI_EXIT_OK;
        if (!cfg->quiet)
            fprintf(stderr,
                    "blobcast-view: %s: %u vertices, %u triangles (%u nodes, %s field, grid "
                    "%dx%dx%d, %.1f ms)\n",
                    cfg->mesh_out, m->nverts, m->ntris, scene->count,
                    scene->field == RC_FIELD_CLASSIC ? "classic" : "bounded", ms.dims[0],
                    ms.dims[1], ms.dims[2], 1e3 * (t2 - t1));
    }
    rc_mesh_destroy(m);
done:
    rc_scene_destroy(scene);
    view_source_destroy(src);
    return status;
}
