/* dump_read.c: recordings of frame streams, the reader half (the layout is in dump.h, the
 * writer and the idea of the format in dump.c).
 *
 * Invariants the reader establishes before it hands out anything:
 *  - the magic, the version and the header record (type, exact length, CRC) are valid, or
 *    open fails: a file with no valid header is not a dump;
 *  - the table of frames (offset, payload length, seq, time) describes a chain of records
 *    that starts right after the header and whose every record header lies inside the
 *    file. With a valid index the chain is checked record header by record header (9 bytes
 *    each, payloads untouched) and must end exactly at the index record; otherwise the
 *    table comes from a scan that checks every CRC and stops at the first bad record;
 *  - a frame handed out was read again, its CRC checked and its payload decoded and
 *    validated by frame_decode at that moment. So whatever happened to the file, a frame
 *    returned holds the bytes that were written, or the call fails naming the offset.
 */
#include "dump_internal.h"

#include "bc_assert.h"
#include "geom.h"
#include "xalloc.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct dump_reader {
    int fd;                   /* -1 for a memory dump */
    const unsigned char *mem; /* the memory dump */
    uint64_t size;            /* bytes of the dump at open */
    dump_meta meta;
    dump_ix_entry *ix;
    uint64_t count;
    int indexed;
    unsigned char scene[GEOM_WIRE_MAX]; /* the validated scene record */
    size_t scene_len;                   /* 0: none */
    unsigned char *buf;                 /* payload buffer for file reads */
    size_t buf_cap;
    char open_msg[256]; /* damage found while opening */
    char note[256];     /* dump_reader_note() */
    char err[256];      /* what dump_reader_error() returns */
};

static void dump_msg(char *dst, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(dst, 256, fmt, ap);
    va_end(ap);
}

/* Points *p at n bytes at off: into the memory dump, or read into r->buf for a file. */
static int dump_read_at(dump_reader *r, uint64_t off, uint64_t n, const unsigned char **p)
{
    if (off > r->size || n > r->size - off)
        return DUMP_E_TRUNC;
    if (r->fd < 0) {
        *p = r->mem + off;
        return 0;
    }
    if (n > r->buf_cap) {
        free(r->buf);
        r->buf_cap = n > 4096 ? (size_t)n : 4096;
        r->buf = xmalloc(r->buf_cap);
    }
    size_t done = 0;
    while (done < n) {
        ssize_t got = pread(r->fd, r->buf + done, (size_t)n - done, (off_t)(off + done));
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0)
            return DUMP_E_IO;
        if (got == 0) /* the file shrank since open */
            return DUMP_E_TRUNC;
        done += (size_t)got;
    }
    *p = r->buf;
    return 0;
}

/* Reads the 9-byte head of the record at off. */
static int dump_read_head(dump_reader *r, uint64_t off, uint8_t *type, uint64_t *len)
{
    const unsigned char *p;
    int rc = dump_read_at(r, off, DUMP_REC_HEAD, &p);
    if (rc)
        return rc;
    *type = p[0];
    memcpy(len, p + 1, 8);
    return 0;
}

/* Largest payload a record of this type may carry: anything bigger is corrupt, so a bad
 * length never turns into a huge allocation. */
static uint64_t dump_max_payload(uint8_t type, uint64_t size)
{
    switch (type) {
    case DUMP_REC_HEADER:
        return DUMP_META_SIZE;
    case DUMP_REC_FRAME:
        return frame_wire_max();
    case DUMP_REC_INDEX:
        return size; /* bounded by the file itself */
    case DUMP_REC_SCENE:
        return GEOM_WIRE_MAX;
    default:
        return 0;
    }
}

/* Reads the whole record at off, checking type, length bound and CRC. *payload points at
 * its payload (valid until the next read on r). */
static int dump_read_record(dump_reader *r, uint64_t off, uint8_t *type, uint64_t *len,
                            const unsigned char **payload)
{
    int rc = dump_read_head(r, off, type, len);
    if (rc)
        return rc;
    if (*type < DUMP_REC_HEADER || *type > DUMP_REC_SCENE ||
        *len > dump_max_payload(*type, r->size))
        return DUMP_E_CORRUPT;
    if (*len + DUMP_REC_OVERHEAD > r->size - off)
        return DUMP_E_TRUNC;
    const unsigned char *p;
    rc = dump_read_at(r, off + DUMP_REC_HEAD, *len + DUMP_REC_CRC, &p);
    if (rc)
        return rc;
    uint32_t crc;
    memcpy(&crc, p + *len, 4);
#ifndef DUMP_FUZZ_IGNORE_CRC /* only the fuzz_dump_nocrc target: lets mutations past the CRC */
    if (crc != dump_crc(*type, *len, p))
        return DUMP_E_CORRUPT;
#endif
    *payload = p;
    return 0;
}

static void dump_ix_push(dump_reader *r, uint64_t *cap, dump_ix_entry e)
{
    if (r->count == *cap) {
        *cap = *cap ? *cap * 2 : 256;
        r->ix = xrealloc_array(r->ix, *cap, sizeof *r->ix);
    }
    r->ix[r->count++] = e;
}

/* Tries the index footer. Returns 1 when the table was built from it, 0 to scan instead
 * (with the reason in r->open_msg). */
static int dump_load_index(dump_reader *r, uint64_t first)
{
    if (r->size < first + DUMP_TRAILER_SIZE)
        return 0;
    const unsigned char *p;
    uint64_t t_off = r->size - DUMP_TRAILER_SIZE;
    if (dump_read_at(r, t_off, DUMP_TRAILER_SIZE, &p))
        return 0;
    if (memcmp(p + 8, dump_ix_magic, 8) != 0)
        return 0; /* no index: a dump cut short or still being written */
    uint64_t ix_off;
    memcpy(&ix_off, p, 8);
    uint8_t type;
    uint64_t len;
    if (ix_off < first || ix_off > t_off || dump_read_record(r, ix_off, &type, &len, &p) ||
        type != DUMP_REC_INDEX || ix_off + DUMP_REC_OVERHEAD + len != t_off || len < 8) {
        dump_msg(r->open_msg, "index at offset %llu invalid; frames found by scanning",
                 (unsigned long long)ix_off);
        return 0;
    }
    uint64_t count;
    memcpy(&count, p, 8);
    if (count > (len - 8) / DUMP_INDEX_ENTRY || len != 8 + count * DUMP_INDEX_ENTRY) {
        dump_msg(r->open_msg, "index at offset %llu has a bad count; frames found by scanning",
                 (unsigned long long)ix_off);
        return 0;
    }
    /* Copy the entries out: the chain check below reads into r->buf. */
    dump_ix_entry *ix = xmalloc_array(count ? count : 1, sizeof *ix);
    for (uint64_t k = 0; k < count; k++) {
        const unsigned char *e = p + 8 + k * DUMP_INDEX_ENTRY;
        memcpy(&ix[k].seq, e, 8);
        memcpy(&ix[k].time, e + 8, 8);
        memcpy(&ix[k].offset, e + 16, 8);
    }
    /* The chain the index describes must be the file's: each entry the next record, a frame,
     * and the last one ending exactly at the index record. */
    uint64_t off = first;
    const char *why = NULL;
    for (uint64_t k = 0; k < count; k++) {
        if (ix[k].offset != off || dump_read_head(r, off, &type, &len) || type != DUMP_REC_FRAME ||
            len > dump_max_payload(type, r->size) || len + DUMP_REC_OVERHEAD > ix_off - off) {
            why = "disagrees with the record";
            break;
        }
        ix[k].len = len;
        off += DUMP_REC_OVERHEAD + len;
    }
    if (!why && off != ix_off)
        why = "leaves records unlisted";
    if (why) {
        dump_msg(r->open_msg, "index at offset %llu %s at offset %llu; frames found by scanning",
                 (unsigned long long)ix_off, why, (unsigned long long)off);
        free(ix);
        return 0;
    }
    r->ix = ix;
    r->count = count;
    return 1;
}

/* Builds the table by reading every record, stopping at the first bad one. */
static void dump_scan(dump_reader *r, uint64_t first)
{
    uint64_t cap = 0, off = first;
    char msg[256] = "";
    while (off < r->size) {
        uint8_t type;
        uint64_t len;
        const unsigned char *p;
        int rc = dump_read_record(r, off, &type, &len, &p);
        if (rc == DUMP_E_TRUNC) {
            dump_msg(msg,
                     "dump truncated: record at offset %llu is incomplete (file ends at "
                     "%llu)",
                     (unsigned long long)off, (unsigned long long)r->size);
            break;
        }
        if (rc) {
            dump_msg(msg, "%s at offset %llu",
                     rc == DUMP_E_IO ? "read error" : "corrupt record (bad CRC, type or length)",
                     (unsigned long long)off);
            break;
        }
        if (type == DUMP_REC_INDEX) {
            /* The frames end here. The index itself is sound (its CRC held), so what failed
             * is the trailer or the chain check, which already left its reason. */
            if (!r->open_msg[0])
                dump_msg(msg,
                         "index at offset %llu not referenced by a valid trailer; frames "
                         "found by scanning",
                         (unsigned long long)off);
            break;
        }
        frame_header h;
        if (type != DUMP_REC_FRAME) {
            dump_msg(msg, "corrupt record: unexpected type %u at offset %llu", type,
                     (unsigned long long)off);
            break;
        }
        if (frame_wire_check(p, (size_t)len, &h)) {
            dump_msg(msg, "frame record at offset %llu fails frame validation",
                     (unsigned long long)off);
            break;
        }
        dump_ix_push(r, &cap, (dump_ix_entry){h.seq, h.time, off, len});
        off += DUMP_REC_OVERHEAD + len;
    }
    if (!msg[0])
        return;
    if (r->open_msg[0]) { /* keep both reasons */
        char both[256];
        snprintf(both, sizeof both, "%.120s; %.120s", msg, r->open_msg);
        memcpy(r->open_msg, both, sizeof both);
    } else {
        memcpy(r->open_msg, msg, sizeof msg);
    }
}

static int dump_reader_init(dump_reader *r)
{
    const unsigned char *p;
    if (dump_read_at(r, 0, DUMP_MAGIC_SIZE, &p) || memcmp(p, dump_magic, 6) != 0)
        return DUMP_E_MAGIC;
    if (p[7] != DUMP_VERSION || p[6] > DUMP_VERSION_MINOR)
        return DUMP_E_VERSION;
    unsigned minor = p[6];
    uint8_t type;
    uint64_t len;
    int rc = dump_read_record(r, DUMP_MAGIC_SIZE, &type, &len, &p);
    if (rc)
        return rc;
    if (type != DUMP_REC_HEADER || len != DUMP_META_SIZE)
        return DUMP_E_CORRUPT;
    dump_meta_unpack(&r->meta, p);
    uint64_t first = DUMP_MAGIC_SIZE + DUMP_REC_OVERHEAD + DUMP_META_SIZE;
    /* Minor 1: the scene record (maybe empty) always follows the header, and is part of it:
     * a dump whose scene record is missing, cut or corrupt does not open, like one with a
     * bad header. A minor-0 dump never has one, so one there means a damaged minor byte. */
    rc = first < r->size ? dump_read_head(r, first, &type, &len) : DUMP_E_TRUNC;
    if (minor >= 1 || (!rc && type == DUMP_REC_SCENE)) {
        if (minor < 1)
            return DUMP_E_CORRUPT;
        rc = dump_read_record(r, first, &type, &len, &p);
        if (rc)
            return rc;
        geom_scene g;
        if (type != DUMP_REC_SCENE || geom_decode(&g, p, (size_t)len) != 0)
            return DUMP_E_CORRUPT;
        memcpy(r->scene, p, (size_t)len);
        r->scene_len = (size_t)len;
        first += DUMP_REC_OVERHEAD + len;
    }
    r->indexed = dump_load_index(r, first);
    if (!r->indexed)
        dump_scan(r, first);
    memcpy(r->err, r->open_msg, sizeof r->err);
    /* No valid index: its writer never closed it, or it was cut (perhaps exactly between
     * two records, which a scan alone cannot tell from a complete dump). */
    if (!r->indexed)
        dump_msg(r->note, "not closed cleanly; %llu frames recovered",
                 (unsigned long long)r->count);
    return 0;
}

static int dump_reader_start(dump_reader **out, dump_reader *r)
{
    int rc = dump_reader_init(r);
    if (rc) {
        dump_reader_destroy(r);
        return rc;
    }
    *out = r;
    return 0;
}

int dump_reader_open(dump_reader **out, const char *path)
{
    *out = NULL;
    if (!path)
        return -EINVAL;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -errno;
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = -errno;
        close(fd);
        return e;
    }
    dump_reader *r = xcalloc(1, sizeof *r);
    r->fd = fd;
    r->size = (uint64_t)st.st_size;
    return dump_reader_start(out, r);
}

int dump_reader_open_mem(dump_reader **out, const void *buf, size_t len)
{
    *out = NULL;
    if (!buf && len)
        return -EINVAL;
    dump_reader *r = xcalloc(1, sizeof *r);
    r->fd = -1;
    r->mem = buf;
    r->size = len;
    return dump_reader_start(out, r);
}

const dump_meta *dump_reader_meta(const dump_reader *r)
{
    return &r->meta;
}

void dump_reader_scene(const dump_reader *r, const void **wire, size_t *len)
{
    *wire = r->scene;
    *len = r->scene_len;
}

uint64_t dump_reader_count(const dump_reader *r)
{
    return r->count;
}

int dump_reader_indexed(const dump_reader *r)
{
    return r->indexed;
}

int dump_reader_frame_raw(dump_reader *r, uint64_t k, const void **wire, size_t *len)
{
    if (k >= r->count) {
        dump_msg(r->err, "frame %llu out of range (dump holds %llu)", (unsigned long long)k,
                 (unsigned long long)r->count);
        return DUMP_E_RANGE;
    }
    const dump_ix_entry *e = &r->ix[k];
    uint8_t type;
    uint64_t n;
    const unsigned char *p;
    int rc = dump_read_record(r, e->offset, &type, &n, &p);
    if (!rc && (type != DUMP_REC_FRAME || n != e->len))
        rc = DUMP_E_CORRUPT;
    if (rc) {
        dump_msg(r->err, "frame %llu: %s at offset %llu", (unsigned long long)k,
                 rc == DUMP_E_TRUNC ? "record truncated"
                 : rc == DUMP_E_IO  ? "read error"
                                    : "corrupt record (bad CRC, type or length)",
                 (unsigned long long)e->offset);
        return rc;
    }
    frame_header h;
    rc = frame_wire_check(p, (size_t)n, &h);
    if (!rc && (h.seq != e->seq || memcmp(&h.time, &e->time, sizeof h.time) != 0))
        rc = DUMP_E_CORRUPT;
    if (rc) {
        dump_msg(r->err, "frame %llu: record at offset %llu: %s", (unsigned long long)k,
                 (unsigned long long)e->offset,
                 rc == DUMP_E_CORRUPT ? "seq or time disagrees with the index"
                                      : frame_strerror(rc));
        return rc == DUMP_E_CORRUPT ? rc : DUMP_E_FRAME;
    }
    *wire = p;
    *len = (size_t)n;
    r->err[0] = 0;
    return 0;
}

int dump_reader_frame(dump_reader *r, uint64_t k, frame *dst)
{
    const void *wire;
    size_t len;
    int rc = dump_reader_frame_raw(r, k, &wire, &len);
    if (rc)
        return rc;
    rc = frame_decode(dst, wire, len);
    if (rc) {
        dump_msg(r->err, "frame %llu: record at offset %llu: %s", (unsigned long long)k,
                 (unsigned long long)r->ix[k].offset, frame_strerror(rc));
        return DUMP_E_FRAME;
    }
    return 0;
}

int dump_reader_frame_info(const dump_reader *r, uint64_t k, uint64_t *seq, double *time)
{
    if (k >= r->count)
        return DUMP_E_RANGE;
    if (seq)
        *seq = r->ix[k].seq;
    if (time)
        *time = r->ix[k].time;
    return 0;
}

int dump_reader_frame_size(const dump_reader *r, uint64_t k, size_t *len)
{
    if (k >= r->count)
        return DUMP_E_RANGE;
    *len = (size_t)r->ix[k].len;
    return 0;
}

uint64_t dump_reader_frame_offset(const dump_reader *r, uint64_t k)
{
    return k < r->count ? r->ix[k].offset : 0;
}

const char *dump_reader_note(const dump_reader *r)
{
    return r->note;
}

const char *dump_reader_error(const dump_reader *r)
{
    return r->err;
}

void dump_reader_destroy(dump_reader *r)
{
    if (!r)
        return;
    if (r->fd >= 0)
        close(r->fd);
    free(r->ix);
    free(r->buf);
    free(r);
}
