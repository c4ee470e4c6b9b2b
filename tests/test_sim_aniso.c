/* test_sim_aniso.c: the simulator's frames carry the anisotropic kernels (frame_fill.h's
 * SPH_FIELD_ANISO, on by default): a valid "aniso" array of 6 components, kernels flattened
 * across the free surface of a column at rest, none when the field is not asked for, and
 * the same matrices as common/aniso computes from the same positions. */
#include "check.h"
#include "frame_fill.h"
#include "test_sim_util.h"

#include <aniso.h>
#include <frame.h>

static const char *column_json =
    "{\"name\": \"column\", \"particles\": 1500, \"tank\": {\"min\": [0, 0, 0], \"max\": "
    "[0.1, 0.2, 0.1]}, \"fluid\": [{\"box\": {\"min\": [0, 0, 0], \"max\": [0.1, 0.1, "
    "0.1]}}]}";

int main(void)
{
    uint32_t fields = 0;
    char bad[32];
    CHECK(sph_fields_parse("aniso", &fields, bad, sizeof bad) == 0 && fields == SPH_FIELD_ANISO,
          "'aniso': expected the bit %u, got %u", (unsigned)SPH_FIELD_ANISO, fields);
    CHECK(sph_fields_parse("all", &fields, bad, sizeof bad) == 0 && (fields & SPH_FIELD_ANISO),
          "'all' without aniso: %u", fields);
    CHECK(SPH_FIELDS_DEFAULT & SPH_FIELD_ANISO, "aniso not on by default");

    sph_world *w = sim_world_from_json(column_json, 1500, 1, 2, SPH_NB_GRID, NULL, NULL);
    frame *f = frame_create(16);
    uint32_t badn = 0;
    CHECK(sph_frame_fill(f, w, 0, SPH_FIELDS_DEFAULT, &badn) == 0, "fill failed at node %u", badn);
    const frame_array *g = frame_array_find(f, FRAME_ARRAY_ANISO);
    CHECK(g && g->components == 6, "expected an \"aniso\" array of 6 components");
    if (g) {
        /* the topmost node of the middle (away from the walls' edges): its kernel is
         * shortest vertically, |G e_y| the largest column */
        uint32_t top = UINT32_MAX;
        for (uint32_t i = 0; i < w->n; i++) {
            const float *x = w->x + 3 * (size_t)i;
            if (fabsf(x[0] - 0.05f) < 0.02f && fabsf(x[2] - 0.05f) < 0.02f &&
                (top == UINT32_MAX || x[1] > w->x[3 * top + 1]))
                top = i;
        }
        const float *m = g->data + 6 * (size_t)top;
        double cy = m[1] * m[1] + m[3] * m[3] + m[4] * m[4];
        double cx = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
        double cz = m[2] * m[2] + m[4] * m[4] + m[5] * m[5];
        CHECK(cy > 2.0 * cx && cy > 2.0 * cz, "top node %u: |G e_y|^2 %.4g vs x %.4g, z %.4g", top,
              cy, cx, cz);
        /* the library on the same positions with the world's thread count gives the same */
        aniso_params p;
        aniso_params_default(&p);
        p.threads = 2;
        float *G = malloc((size_t)w->n * 6 * sizeof *G);
        float R = f->hdr.radius;
        CHECK(aniso_compute(&p, w->x, 3, w->n, w->n + w->nb, R, NULL, NULL, 0, G, NULL, NULL) == 0,
              "compute");
        CHECK(!memcmp(G, g->data, (size_t)w->n * 6 * sizeof *G),
              "the frame's matrices differ from aniso_compute's");
        free(G);
        /* encoded and decoded, the frame keeps them */
        size_t cap = frame_encoded_size(f);
        unsigned char *buf = malloc(cap);
        long len = frame_encode(f, buf, cap);
        frame *d = frame_create(1);
        CHECK(len > 0 && frame_decode(d, buf, (size_t)len) == 0, "round trip failed");
        const frame_array *gd = frame_array_find(d, FRAME_ARRAY_ANISO);
        CHECK(gd && !memcmp(gd->data, g->data, (size_t)w->n * 6 * sizeof(float)),
              "decoded matrices differ");
        frame_destroy(d);
        free(buf);
    }
    /* without the field, no array (and one left from an earlier fill is removed) */
    CHECK(sph_frame_fill(f, w, 1, SPH_FIELD_VELOCITY, &badn) == 0, "fill without aniso");
    CHECK(frame_array_find(f, FRAME_ARRAY_ANISO) == NULL, "aniso present though not asked for");
    frame_destroy(f);
    sph_world_destroy(w);
    return test_finish("test_sim_aniso");
}
