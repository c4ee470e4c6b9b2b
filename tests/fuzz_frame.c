/* fuzz_frame: libFuzzer target for frame_decode.
 *
 * Any input must decode without a crash, a leak or undefined behaviour; an input that
 * decodes must be a valid frame. A version 2 input re-encodes to itself byte for byte (all
 * but the minor and reserved words, which a reader of this minor does not keep); a version 1
 * input, which is read but never written, re-encodes to a version 2 frame that decodes to
 * the same nodes and arrays. Built only with BLOBCAST_FUZZ=ON. */
#include "frame.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    frame *f = frame_create(4);
    if (frame_decode(f, data, size) == 0) {
        if (frame_validate(f, NULL) != 0)
            abort();
        uint16_t version;
        memcpy(&version, data + 4, 2);
        size_t n2 = frame_encoded_size(f);
        unsigned char *again = malloc(n2 ? n2 : 1);
        long n = frame_encode(f, again, n2);
        if (n != (long)n2)
            abort();
        if (version == FRAME_VERSION) {
            if (n2 != size || memcmp(again, data, 76) != 0 ||
                memcmp(again + FRAME_HEADER_SIZE, data + FRAME_HEADER_SIZE,
                       size - FRAME_HEADER_SIZE) != 0)
                abort();
        } else {
            frame *g = frame_create(4);
            if (frame_decode(g, again, n2) != 0 || g->hdr.node_count != f->hdr.node_count ||
                g->array_count != f->array_count ||
                memcmp(g->nodes, f->nodes, f->hdr.node_count * sizeof *f->nodes) != 0)
                abort();
            for (uint32_t k = 0; k < f->array_count; k++)
                if (strcmp(g->arrays[k].name, f->arrays[k].name) ||
                    g->arrays[k].components != f->arrays[k].components ||
                    memcmp(g->arrays[k].data, f->arrays[k].data,
                           (size_t)f->hdr.node_count * f->arrays[k].components * 4) != 0)
                    abort();
            frame_destroy(g);
        }
        free(again);
    }
    frame_header h;
    (void)frame_decode_header(&h, data, size);
    frame_destroy(f);
    return 0;
}
