/* fuzz_frame: libFuzzer target for frame_decode.
 *
 * Any input must decode without a crash, a leak or undefined behaviour; an input that
 * decodes must be a valid frame whose re-encoding gives back the input byte for byte (all
 * but the reserved word, which readers ignore). Built only with BLOBCAST_FUZZ=ON. */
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
        unsigned char *again = malloc(size ? size : 1);
        long n = frame_encode(f, again, size);
        if (n != (long)size || memcmp(again, data, 76) != 0 ||
            memcmp(again + FRAME_HEADER_SIZE, data + FRAME_HEADER_SIZE, size - FRAME_HEADER_SIZE) !=
                0)
            abort();
        free(again);
    }
    frame_header h;
    (void)frame_decode_header(&h, data, size);
    frame_destroy(f);
    return 0;
}
