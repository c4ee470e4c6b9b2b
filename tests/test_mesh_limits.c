/* test_mesh_limits.c: the node set's limits and the loops they protect.
 *
 * core_nodeset_add and core_nodeset_from_frame refuse what would reach the renderers as inf, NaN or
 * a zero radius (values finite as doubles are checked after conversion to float by the loaders;
 * here the floats themselves: inf, a denormal radius, 3e38). core_grid_create, whose cell grows
 * until the grid fits, returns on nodes whose extent is not finite (it looped forever on inf -
 * inf). Marching cubes of nodes sitting on a floor pokes below it by up to R; mesh_tris_clamp_box
 * puts every vertex inside the box and keeps the mesh closed.
 */
#include "check.h"
#include "field.h"
#include "frame.h"
#include "mcubes.h"
#include "nodeset.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <unistd.h>

static void test_add(void)
{
    core_nodeset *s = core_nodeset_create();
    CHECK(core_nodeset_add(s, 0, 0, 0, 1, 1, 0) == 0, "a plain node is accepted");
    static const float bad[][6] = {
        {INFINITY, 0, 0, 1, 1, 0}, {0, NAN, 0, 1, 1, 0},  {0, 0, 3e38f, 1, 1, 0},
        {0, 0, 0, 0, 1, 0},        {0, 0, 0, 1e-40f, 1, 0}, {0, 0, 0, INFINITY, 1, 0},
        {0, 0, 0, 1, 0, 0},        {0, 0, 0, 1, 1, NAN},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const float *b = bad[i];
        CHECK(core_nodeset_add(s, b[0], b[1], b[2], b[3], b[4], b[5]) == -EINVAL,
              "case %zu (%g %g %g r %g s %g a %g) must be refused", i, b[0], b[1], b[2], b[3], b[4],
              b[5]);
    }
    CHECK(s->count == 1, "refused nodes are not added (count %u)", s->count);
    frame *f = frame_create(2);
    f->hdr.node_count = 2;
    f->nodes[0] = (frame_node){0, 0, 0, 1};
    f->nodes[1] = (frame_node){1, 0, 0, 1e-30f}; /* passes frame_validate (> 0) */
    CHECK(core_nodeset_from_frame(s, f) == -EINVAL && s->count == 1,
          "a frame with a radius below NF_RADIUS_MIN is refused, the scene unchanged (%u)",
          s->count);
    f->nodes[1].r = 1;
    CHECK(core_nodeset_from_frame(s, f) == 0 && s->count == 2, "a good frame is taken");
    frame_destroy(f);
    core_nodeset_destroy(s);
}

static void on_alarm(int sig)
{
    (void)sig;
    static const char msg[] = "test_mesh_limits: FAIL: core_grid_create did not return in 10 s\n";
    if (write(2, msg, sizeof msg - 1) < 0) {
    }
    _exit(1);
}

static void test_grid_bound(void)
{
    signal(SIGALRM, on_alarm);
    alarm(10);
    core_node n[3] = {{.x = -INFINITY, .r = 1, .s = 1},
                      {.x = INFINITY, .r = 1, .s = 1},
                      {.y = NAN, .r = 1, .s = 1}};
    core_grid *g = core_grid_create(n, 3, 0.0);
    CHECK(g != NULL && g->dim[0] >= 1 && g->dim[1] >= 1 && g->dim[2] >= 1,
          "core_grid_create returns a grid for non-finite extents");
    core_grid_destroy(g);
    /* finite but huge: the cell grows until the grid fits */
    core_node m[2] = {{.x = -1e18f, .r = 1, .s = 1},
                      {.x = 1e18f, .y = 1e18f, .z = 1e18f, .r = 1, .s = 1}};
    g = core_grid_create(m, 2, 0.0);
    double cells = (double)g->dim[0] * g->dim[1] * g->dim[2];
    CHECK(cells <= 8.0 * 1048576.0 && g->cell > 1e11, "huge extent: %g cells of %g", cells,
          g->cell);
    core_grid_destroy(g);
    alarm(0);
}

static void test_clamp(void)
{
    core_nodeset *s = core_nodeset_create();
    s->threshold = 0.4f;
    for (int i = 0; i < 27; i++)
        core_nodeset_add(s, 0.05f * (float)(i % 3), 0.05f * (float)(i / 3 % 3),
                         0.05f * (float)(i / 9), 0.09f, 1, 0);
    mesh_tris *m = mesh_tris_create();
    mesh_mcubes_opts o = mesh_mcubes_opts_default();
    o.n = 32;
    CHECK(mesh_mcubes_extract(s, &o, m, NULL) == 0 && m->ntris > 0, "mesh of a block");
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}; /* the block sits in a tank's corner */
    uint32_t below = 0;
    for (uint32_t v = 0; v < m->nverts; v++)
        below += m->pos[3 * v + 1] < 0.0f;
    CHECK(below > 0, "without clipping the surface reaches below the floor (%u vertices)", below);
    uint64_t open0 = mesh_tris_open_edges(m);
    uint32_t moved = mesh_tris_clamp_box(m, lo, hi);
    uint32_t out = 0, floor_up = 0;
    for (uint32_t v = 0; v < m->nverts; v++) {
        for (int k = 0; k < 3; k++)
            out += m->pos[3 * v + k] < lo[k] || m->pos[3 * v + k] > hi[k];
        if (m->pos[3 * v + 1] == 0.0f && m->pos[3 * v] > 0.01f && m->pos[3 * v + 2] > 0.01f)
            floor_up += m->nrm[3 * v + 1] == -1.0f;
    }
    CHECK(moved >= below && out == 0, "clamped: %u moved, %u still outside", moved, out);
    CHECK(floor_up > 0, "vertices on the floor get the floor's outward normal (0,-1,0)");
    CHECK(open0 == 0 && mesh_tris_open_edges(m) == 0, "the mesh stays closed (%llu open edges)",
          (unsigned long long)mesh_tris_open_edges(m));
    mesh_tris_destroy(m);
    core_nodeset_destroy(s);
}

int main(void)
{
    test_add();
    test_grid_bound();
    test_clamp();
    return test_finish("test_mesh_limits");
}
