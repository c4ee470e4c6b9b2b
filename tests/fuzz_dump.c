/* fuzz_dump: libFuzzer target for the dump reader (dump_reader_open_mem and reading every
 * frame it lists).
 *
 * Any input must open or fail without a crash, a leak or undefined behaviour; every frame
 * the reader hands out as raw bytes must also decode (the same bytes were validated), and
 * the table must never list more frames than the input could hold. Built only with
 * BLOBCAST_FUZZ=ON. */
#include "dump.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dump_reader *r = NULL;
    if (dump_reader_open_mem(&r, data, size) != 0)
        return 0;
    uint64_t n = dump_reader_count(r);
    /* Each frame record takes at least 13 + FRAME_HEADER_SIZE bytes. */
    if (n > size / (13 + FRAME_HEADER_SIZE))
        abort();
    (void)dump_reader_meta(r)->params[0];
    frame *f = frame_create(4);
    for (uint64_t k = 0; k < n; k++) {
        uint64_t seq;
        double t;
        size_t len;
        const void *raw;
        if (dump_reader_frame_info(r, k, &seq, &t) || dump_reader_frame_size(r, k, &len))
            abort();
        int raw_ok = dump_reader_frame_raw(r, k, &raw, &len) == 0;
        int dec_ok = dump_reader_frame(r, k, f) == 0;
        if (raw_ok != dec_ok || (dec_ok && (f->hdr.seq != seq || f->hdr.time != t)))
            abort();
        if (!dec_ok && !strstr(dump_reader_error(r), "offset"))
            abort();
    }
    (void)dump_reader_frame(r, n, f);
    frame_destroy(f);
    dump_reader_destroy(r);
    return 0;
}
