/* nodefile_vtkxml.c: VTK XML node files (nodefile.h), UnstructuredGrid (.vtu) and PolyData
 * (.vtp), as particle codes and ParaView's "Save Data" write them.
 *
 * The XML is read by expat; what the file says is only collected while it parses (the
 * pieces, and for each DataArray of Points, PointData and FieldData its attributes and, for
 * inline data, its text), and decoded afterwards, when every count is known. Each piece's
 * Points are the nodes, pieces concatenated in file order; each PointData array (by name,
 * present in every piece) goes through the legacy reader's nf_vtk_point_array, so names,
 * radius/strength, and a 9-component "aniso" tensor mean what they mean there. CellData
 * arrays are listed as ignored; cells are not read. A FieldData TimeValue (ParaView) or TIME
 * of one tuple is the frame's time.
 *
 * Encodings of a DataArray:
 *   ascii     numbers in the element's text;
 *   binary    base64 in the text: a header (header_type UInt32 or UInt64, the byte_order's)
 *             then the data, each base64 on its own or together (decoded quantum by
 *             quantum, so both read the same);
 *   appended  at offset into the AppendedData block after its '_', raw or base64, laid out
 *             the same way.
 * Uncompressed, the header is the data's byte count; with vtkZLibDataCompressor it is
 * [blocks, block size, last block size, each block's compressed size] and zlib blocks follow.
 * Every declared size is checked against what the point count wants and what the file still
 * holds before anything is allocated from it; each block must inflate to its declared size.
 * The raw appended block is not XML: expat reads the file up to AppendedData's start tag.
 */
#include "nodefile_internal.h"

#include "frame.h"
#include "xalloc.h"

#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <zlib.h>

enum { SEC_NONE, SEC_POINTS, SEC_POINTDATA, SEC_CELLDATA, SEC_FIELDDATA, SEC_OTHER };
enum { ENC_ASCII, ENC_BINARY, ENC_APPENDED };
#define XA_MAX_RECORDS 4096 /* DataArrays kept, over all pieces */
#define XA_MAX_PIECES 65536

typedef struct xa_arr {
    uint32_t piece;
    int section, type, enc;
    char name[128];
    uint64_t ncomp, offset, tuples; /* tuples: NumberOfTuples (FieldData), 0 when not given */
    int has_offset;
    char *text; /* inline data (ascii, binary), owned */
    size_t tlen, tcap;
} xa_arr;

typedef struct xa_file {
    const nf_ctx *c;
    nf_data *d;
    XML_Parser xp;
    int failed, depth, root_seen, dataset_depth, section, section_depth;
    int big, hsize, zlib;
    xa_arr *arr;
    uint32_t narr, cap;
    xa_arr *cur; /* the DataArray whose text is being collected, at depth cur_depth */
    int cur_depth;
    uint64_t *piece_n;
    uint32_t npieces;
    uint64_t total;
    int app_b64, has_app;
} xa_file;

static const char *attr(const char **at, const char *key)
{
    for (int i = 0; at[i]; i += 2)
        if (strcmp(at[i], key) == 0)
            return at[i + 1];
    return NULL;
}

/* Stops the parse with "NAME:LINE: what" (the line expat is at). */
__attribute__((format(printf, 2, 3))) static void xa_fail(xa_file *f, const char *fmt, ...)
{
    if (f->failed)
        return;
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    nf_fail(f->c, (long)XML_GetCurrentLineNumber(f->xp), "%s", what);
    f->failed = 1;
    XML_StopParser(f->xp, XML_FALSE);
}

/* xa_fail, then return from the (void) handler. */
#define XA_FAIL(...)                                                                               \
    do {                                                                                           \
        xa_fail(__VA_ARGS__);                                                                      \
        return;                                                                                    \
    } while (0)

static int xa_type(const char *s)
{
    static const struct {
        const char *name;
        int type;
    } t[] = {{"Int8", NF_T_I8},     {"UInt8", NF_T_U8},   {"Int16", NF_T_I16},
             {"UInt16", NF_T_U16},  {"Int32", NF_T_I32},  {"UInt32", NF_T_U32},
             {"Int64", NF_T_I64},   {"UInt64", NF_T_U64}, {"Float32", NF_T_F32},
             {"Float64", NF_T_F64}, {"Char", NF_T_I8},    {"UChar", NF_T_U8}};
    for (size_t i = 0; s && i < sizeof t / sizeof t[0]; i++)
        if (strcmp(s, t[i].name) == 0)
            return t[i].type;
    return NF_T_NONE;
}

/* A whole decimal number attribute (<= max) into *v; 0 or -1. */
static int count_attr(const char *s, uint64_t max, uint64_t *v)
{
    double x;
    if (!s || nf_parse_number(s, &x) != 0 || !(x >= 0) || x > (double)max || x != floor(x))
        return -1;
    *v = (uint64_t)x;
    return 0;
}

static void vtkfile_start(xa_file *f, const char **at)
{
    const char *type = attr(at, "type"), *bo = attr(at, "byte_order"),
               *ht = attr(at, "header_type"), *cmp = attr(at, "compressor");
    if (type && strcmp(type, "Collection") == 0)
        XA_FAIL(f, "a .pvd collection names a series of files: give it to blobcast-ring "
                   "import");
    if (!type || (strcmp(type, "UnstructuredGrid") != 0 && strcmp(type, "PolyData") != 0))
        XA_FAIL(f,
                "VTKFile type '%s': only UnstructuredGrid (.vtu) and PolyData (.vtp) "
                "hold particles",
                type ? type : "(none)");
    f->big = bo && strcmp(bo, "BigEndian") == 0;
    if (bo && !f->big && strcmp(bo, "LittleEndian") != 0)
        XA_FAIL(f, "byte_order '%s': expected LittleEndian or BigEndian", bo);
    f->hsize = 4;
    if (ht && strcmp(ht, "UInt64") == 0)
        f->hsize = 8;
    else if (ht && strcmp(ht, "UInt32") != 0)
        XA_FAIL(f, "header_type '%s': expected UInt32 or UInt64", ht);
    f->zlib = cmp && *cmp;
    if (f->zlib && strcmp(cmp, "vtkZLibDataCompressor") != 0)
        XA_FAIL(f,
                "compressor '%s' is not read (only vtkZLibDataCompressor): save the file again "
                "with zlib or no compression (ParaView's Compressor Type; a VTK script's "
                "writer.SetCompressorTypeToZLib())",
                cmp);
}

static void dataarray_start(xa_file *f, const char **at)
{
    const char *name = attr(at, "Name"), *type = attr(at, "type"), *fmt = attr(at, "format");
    if (f->section == SEC_CELLDATA) {
        nf_ignore(f->d, name ? name : "(unnamed)", "cell data");
        return;
    }
    if (f->section != SEC_POINTS && f->section != SEC_POINTDATA && f->section != SEC_FIELDDATA)
        return; /* cells, offsets, types: not read */
    if (f->section != SEC_FIELDDATA && !f->npieces)
        XA_FAIL(f, "DataArray '%s' outside a Piece", name ? name : "");
    if (f->narr >= XA_MAX_RECORDS)
        XA_FAIL(f, "more than 4096 data arrays");
    xa_arr a;
    memset(&a, 0, sizeof a);
    a.piece = f->npieces ? f->npieces - 1 : 0;
    a.section = f->section;
    snprintf(a.name, sizeof a.name, "%s", name ? name : f->section == SEC_POINTS ? "Points" : "");
    a.type = xa_type(type);
    a.ncomp = 1;
    const char *nc = attr(at, "NumberOfComponents");
    if (nc && count_attr(nc, 1u << 20, &a.ncomp) != 0)
        XA_FAIL(f, "DataArray '%s': bad NumberOfComponents '%s'", a.name, nc);
    const char *nt = attr(at, "NumberOfTuples");
    if (nt && count_attr(nt, 1u << 30, &a.tuples) != 0)
        XA_FAIL(f, "DataArray '%s': bad NumberOfTuples '%s'", a.name, nt);
    if (!fmt || strcmp(fmt, "ascii") == 0)
        a.enc = ENC_ASCII;
    else if (strcmp(fmt, "binary") == 0)
        a.enc = ENC_BINARY;
    else if (strcmp(fmt, "appended") == 0)
        a.enc = ENC_APPENDED;
    else
        XA_FAIL(f, "DataArray '%s': format '%s' (expected ascii, binary or appended)", a.name, fmt);
    const char *off = attr(at, "offset");
    if (a.enc == ENC_APPENDED && count_attr(off, (uint64_t)1 << 62, &a.offset) != 0)
        XA_FAIL(f, "DataArray '%s': appended without a valid offset ('%s')", a.name,
                off ? off : "(none)");
    if (f->narr == f->cap) {
        f->cap = f->cap ? 2 * f->cap : 32;
        f->arr = xrealloc_array(f->arr, f->cap, sizeof *f->arr);
    }
    f->arr[f->narr] = a;
    f->cur = a.enc == ENC_APPENDED ? NULL : &f->arr[f->narr];
    f->cur_depth = f->depth;
    f->narr++;
}

static void XMLCALL on_start(void *ud, const XML_Char *el, const XML_Char **at)
{
    xa_file *f = ud;
    f->depth++;
    if (f->failed)
        return;
    if (!f->root_seen) {
        f->root_seen = 1;
        if (strcmp(el, "VTKFile") != 0)
            XA_FAIL(f, "the root element is <%s>, not <VTKFile>", el);
        vtkfile_start(f, at);
        return;
    }
    if (strcmp(el, "UnstructuredGrid") == 0 || strcmp(el, "PolyData") == 0) {
        f->dataset_depth = f->depth;
    } else if (strcmp(el, "Piece") == 0) {
        uint64_t n;
        const char *np = attr(at, "NumberOfPoints");
        if (count_attr(np, UINT32_MAX, &n) != 0)
            XA_FAIL(f, "Piece: bad NumberOfPoints '%s'", np ? np : "(none)");
        f->total += n;
        if (f->total > f->c->max_nodes || f->npieces >= XA_MAX_PIECES)
            XA_FAIL(f, "more than the node limit of points (or 65536 pieces)");
        f->piece_n = xrealloc_array(f->piece_n, f->npieces + 1, sizeof *f->piece_n);
        f->piece_n[f->npieces++] = n;
    } else if (strcmp(el, "DataArray") == 0) {
        dataarray_start(f, at);
    } else if (strcmp(el, "AppendedData") == 0) {
        const char *e = attr(at, "encoding");
        f->has_app = 1;
        f->app_b64 = e && strcmp(e, "base64") == 0;
        if (e && !f->app_b64 && strcmp(e, "raw") != 0)
            XA_FAIL(f, "AppendedData encoding '%s' (expected raw or base64)", e);
    } else if (!f->section) {
        static const struct {
            const char *el;
            int sec;
        } secs[] = {{"Points", SEC_POINTS},
                    {"PointData", SEC_POINTDATA},
                    {"CellData", SEC_CELLDATA},
                    {"FieldData", SEC_FIELDDATA}};
        f->section = SEC_OTHER;
        for (size_t i = 0; i < sizeof secs / sizeof secs[0]; i++)
            if (strcmp(el, secs[i].el) == 0)
                f->section = secs[i].sec;
        f->section_depth = f->depth;
    }
}

static void XMLCALL on_end(void *ud, const XML_Char *el)
{
    xa_file *f = ud;
    (void)el;
    if (f->section && f->depth == f->section_depth)
        f->section = SEC_NONE;
    if (f->cur && f->depth == f->cur_depth)
        f->cur = NULL;
    f->depth--;
}

static void XMLCALL on_text(void *ud, const XML_Char *s, int len)
{
    xa_file *f = ud;
    xa_arr *a = f->cur;
    if (!a || f->failed || len <= 0 || f->depth != f->cur_depth)
        return; /* VTK 9's InformationKey elements inside a DataArray are not its data */
    if (a->tlen + (size_t)len + 1 > a->tcap) {
        a->tcap = (a->tlen + (size_t)len + 1) * 2;
        a->text = xrealloc(a->text, a->tcap);
    }
    memcpy(a->text + a->tlen, s, (size_t)len);
    a->tlen += (size_t)len;
    a->text[a->tlen] = '\0';
}

/* ---- decoding ---- */

/* Bytes from raw data or base64 text. Base64 is decoded four characters at a time, so
 * separately encoded streams (VTK's header, then its data) read as one. */
typedef struct xa_src {
    const unsigned char *p, *end;
    int b64;
    unsigned char q[3];
    int qn, qi;
    const char *why; /* set when a read fails */
} xa_src;

static int b64_value(unsigned char ch)
{
    if (ch >= 'A' && ch <= 'Z')
        return ch - 'A';
    if (ch >= 'a' && ch <= 'z')
        return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9')
        return ch - '0' + 52;
    return ch == '+' ? 62 : ch == '/' ? 63 : -1;
}

static int b64_quantum(xa_src *s)
{
    unsigned char ch[4];
    int n = 0;
    while (n < 4 && s->p < s->end) {
        unsigned char x = *s->p++;
        if (x != ' ' && x != '\n' && x != '\r' && x != '\t')
            ch[n++] = x;
    }
    if (n < 4) {
        s->why = "the base64 data is cut short";
        return -1;
    }
    int v[4];
    for (int k = 0; k < 4; k++)
        v[k] = ch[k] == '=' && k >= 2 ? 0 : b64_value(ch[k]);
    if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[3] < 0 || (ch[2] == '=' && ch[3] != '=')) {
        s->why = "a character that is not base64";
        return -1;
    }
    uint32_t w = (uint32_t)v[0] << 18 | (uint32_t)v[1] << 12 | (uint32_t)v[2] << 6 | (uint32_t)v[3];
    s->q[0] = (unsigned char)(w >> 16);
    s->q[1] = (unsigned char)(w >> 8);
    s->q[2] = (unsigned char)w;
    s->qn = ch[2] == '=' ? 1 : ch[3] == '=' ? 2 : 3;
    s->qi = 0;
    return 0;
}

/* At most how many bytes s can still give (to check a declared size before allocating). */
static uint64_t src_left(const xa_src *s)
{
    uint64_t n = (uint64_t)(s->end - s->p);
    return s->b64 ? n / 4 * 3 + (uint64_t)(s->qn - s->qi) : n;
}

static int src_read(xa_src *s, unsigned char *out, uint64_t n)
{
    if (!s->b64) {
        if (n > (uint64_t)(s->end - s->p)) {
            s->why = "the file ends inside the data";
            return -1;
        }
        memcpy(out, s->p, n);
        s->p += n;
        return 0;
    }
    for (uint64_t i = 0; i < n; i++) {
        if (s->qi == s->qn && b64_quantum(s) != 0)
            return -1;
        out[i] = s->q[s->qi++];
    }
    return 0;
}

static int src_word(xa_src *s, int hsize, int big, uint64_t *v)
{
    unsigned char b[8];
    if (src_read(s, b, (uint64_t)hsize) != 0)
        return -1;
    *v = 0;
    for (int i = 0; i < hsize; i++)
        *v |= (uint64_t)b[big ? hsize - 1 - i : i] << (8 * i);
    return 0;
}

/* One DataArray's binary payload (after s's start) of want bytes into out. 0, or -1 with
 * the reason in why. */
static int decode_bytes(const xa_file *f, xa_src *s, uint64_t want, unsigned char *out, char *why,
                        size_t wn)
{
    uint64_t h[3];
    if (!f->zlib) {
        if (src_word(s, f->hsize, f->big, &h[0]) != 0)
            return snprintf(why, wn, "%s", s->why), -1;
        if (h[0] != want)
            return snprintf(why, wn, "its header says %llu bytes, the point count wants %llu%s",
                            (unsigned long long)h[0], (unsigned long long)want,
                            h[0] < want ? " (the array is shorter)" : ""),
                   -1;
        if (want > src_left(s))
            return snprintf(why, wn, "the file ends inside its %llu bytes",
                            (unsigned long long)want),
                   -1;
        if (src_read(s, out, want) != 0)
            return snprintf(why, wn, "%s", s->why), -1;
        return 0;
    }
    for (int k = 0; k < 3; k++)
        if (src_word(s, f->hsize, f->big, &h[k]) != 0)
            return snprintf(why, wn, "compression header: %s", s->why), -1;
    uint64_t nb = h[0], bs = h[1], last = h[2] ? h[2] : h[1];
    if ((nb && (bs == 0 || last > bs || nb - 1 > want / bs || (nb - 1) * bs + last != want)) ||
        (!nb && want))
        return snprintf(why, wn,
                        "compression header: %llu blocks of %llu bytes (last %llu), the point "
                        "count wants %llu bytes",
                        (unsigned long long)nb, (unsigned long long)bs, (unsigned long long)h[2],
                        (unsigned long long)want),
               -1;
    if (nb > src_left(s) / (uint64_t)f->hsize)
        return snprintf(why, wn, "the file ends inside the compression header"), -1;
    uint64_t *cs = xmalloc_array(nb ? nb : 1, sizeof *cs), csum = 0, cmax = 0;
    int rc = 0;
    for (uint64_t k = 0; k < nb; k++)
        if (src_word(s, f->hsize, f->big, &cs[k]) != 0) /* cannot fail: checked above */
            cs[k] = UINT64_MAX;
    uint64_t left = src_left(s);
    for (uint64_t k = 0; k < nb && !rc; k++) {
        cmax = cs[k] > cmax ? cs[k] : cmax;
        if (cs[k] > left - csum) {
            snprintf(why, wn, "block %llu's compressed size %llu runs past the file's end",
                     (unsigned long long)k, (unsigned long long)cs[k]);
            rc = -1;
        } else {
            csum += cs[k];
        }
    }
    unsigned char *tmp = rc ? NULL : xmalloc(cmax ? cmax : 1);
    for (uint64_t k = 0; k < nb && !rc; k++) {
        uLongf got = (uLongf)(k + 1 == nb ? last : bs);
        uLongf expect = got;
        if (src_read(s, tmp, cs[k]) != 0) {
            snprintf(why, wn, "block %llu: %s", (unsigned long long)k, s->why);
            rc = -1;
            break;
        }
        int z = uncompress(out + k * bs, &got, tmp, (uLong)cs[k]);
        if (z != Z_OK || got != expect) {
            snprintf(why, wn, "block %llu: zlib: %s (it should inflate to %llu bytes from %llu)",
                     (unsigned long long)k,
                     z == Z_OK          ? "fewer bytes than declared"
                     : z == Z_BUF_ERROR ? "more bytes than declared, or cut short"
                                        : "damaged data",
                     (unsigned long long)expect, (unsigned long long)cs[k]);
            rc = -1;
        }
    }
    free(tmp);
    free(cs);
    return rc;
}

/* Array a's nvals values (its type) into out. 0, or -EINVAL naming the array. */
static int decode(const xa_file *f, const xa_arr *a, const unsigned char *app, size_t app_len,
                  uint64_t nvals, double *out)
{
    char why[256];
    if (a->enc == ENC_ASCII) {
        const char *p = a->text ? a->text : "";
        uint64_t i = 0;
        for (; i < nvals; i++) {
            char *e;
            while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t')
                p++;
            double v = strtod(p, &e);
            if (e == p)
                break;
            out[i] = v;
            p = e;
        }
        while (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t')
            p++;
        if (i < nvals)
            return nf_fail(f->c, 0, "DataArray '%s' (piece %u): %s after %llu of %llu values",
                           a->name, a->piece, *p ? "not a number" : "the text ends",
                           (unsigned long long)i, (unsigned long long)nvals);
        if (*p)
            return nf_fail(f->c, 0,
                           "DataArray '%s' (piece %u): more than the %llu values its "
                           "points want",
                           a->name, a->piece, (unsigned long long)nvals);
        return 0;
    }
    xa_src s = {0};
    if (a->enc == ENC_BINARY) {
        s.p = (const unsigned char *)(a->text ? a->text : "");
        s.end = s.p + a->tlen;
        s.b64 = 1;
    } else {
        if (!f->has_app || a->offset > app_len)
            return nf_fail(f->c, 0,
                           "DataArray '%s' (piece %u): offset %llu is past the appended "
                           "data (%zu bytes)",
                           a->name, a->piece, (unsigned long long)a->offset, app_len);
        s.p = app + a->offset;
        s.end = app + app_len;
        s.b64 = f->app_b64;
    }
    int sz = nf_scalar_size(a->type);
    uint64_t want = nvals * (uint64_t)sz;
    unsigned char *raw = xmalloc(want ? want : 1); /* nvals is the point count's: checked */
    if (decode_bytes(f, &s, want, raw, why, sizeof why) != 0) {
        free(raw);
        return nf_fail(f->c, 0, "DataArray '%s' (piece %u): %s", a->name, a->piece, why);
    }
    for (uint64_t i = 0; i < nvals; i++)
        out[i] = nf_read_scalar(raw + i * (uint64_t)sz, a->type, f->big);
    free(raw);
    return 0;
}

/* Whether the file could hold nvals values of a at all (a number takes a character and a
 * blank, base64 four characters for three bytes, zlib inflates at most 1032-fold), within a
 * factor of two: checked before the values' buffers are allocated, so that a short file
 * cannot ask for the node limit's worth of memory. 0, or -EINVAL naming the array. */
static int plausible(const xa_file *f, const xa_arr *a, size_t app_len, uint64_t nvals)
{
    uint64_t bytes = nvals * (uint64_t)nf_scalar_size(a->type), room;
    if (a->enc == ENC_ASCII) {
        room = a->tlen / 2 + 1;
        bytes = nvals;
    } else if (a->enc == ENC_BINARY) {
        room = a->tlen / 4 * 3;
    } else {
        room = a->offset <= app_len ? app_len - a->offset : 0;
        room = f->app_b64 ? room / 4 * 3 : room;
    }
    if (f->zlib && a->enc != ENC_ASCII)
        room = room > UINT64_MAX / 1032 ? UINT64_MAX : room * 1032;
    if (bytes <= 2 * room + 4096) /* loose: decode gives the exact message for a short array */
        return 0;
    return nf_fail(
        f->c, 0, "DataArray '%s' (piece %u): %llu values, and the file holds at most %llu%s",
        a->name, a->piece, (unsigned long long)nvals,
        (unsigned long long)(a->enc == ENC_ASCII ? room : room / (uint64_t)nf_scalar_size(a->type)),
        a->enc == ENC_ASCII ? " numbers there" : "");
}

static const xa_arr *find(const xa_file *f, uint32_t piece, int section, const char *name)
{
    for (uint32_t i = 0; i < f->narr; i++)
        if (f->arr[i].piece == piece && f->arr[i].section == section &&
            (!name || strcmp(f->arr[i].name, name) == 0))
            return &f->arr[i];
    return NULL;
}

/* Every piece's Points into d's nodes, checked as coordinates. */
static int read_points(xa_file *f, const unsigned char *app, size_t app_len)
{
    uint64_t base = 0;
    char what[192];
    static const char *labels[] = {"x", "y", "z"};
    for (uint32_t p = 0; p < f->npieces; base += f->piece_n[p], p++) {
        uint64_t n = f->piece_n[p];
        const xa_arr *a = find(f, p, SEC_POINTS, NULL);
        if (!a && n)
            return nf_fail(f->c, 0, "piece %u: %llu points but no Points array", p,
                           (unsigned long long)n);
        if (!a)
            continue;
        if (a->ncomp != 3 || !a->type)
            return nf_fail(f->c, 0, "piece %u: Points must be 3 numbers a point", p);
        int rc = plausible(f, a, app_len, 3 * n);
        if (rc)
            return rc;
        double *v = xmalloc_array(n ? 3 * n : 1, sizeof *v);
        rc = decode(f, a, app, app_len, 3 * n, v);
        for (uint64_t i = 0; i < n && !rc; i++) {
            float q[3];
            for (int k = 0; k < 3 && !rc; k++)
                if (nf_check_value(NF_COORD, labels[k], v[3 * i + k], &q[k], what, sizeof what))
                    rc = nf_fail(f->c, 0, "point %llu: %s", (unsigned long long)(base + i), what);
            if (!rc && !nf_stopped(f->c, base + i, &rc))
                nf_push(f->d, f->c, q, -1.0f, -1.0f); /* within the limit: checked */
        }
        free(v);
        if (rc)
            return rc;
    }
    return 0;
}

/* Each PointData array of piece 0, concatenated over the pieces, into d. */
static int read_point_data(xa_file *f, const unsigned char *app, size_t app_len)
{
    for (uint32_t i = 0; i < f->narr; i++) {
        const xa_arr *a0 = &f->arr[i];
        if (a0->piece != 0 || a0->section != SEC_POINTDATA)
            continue;
        if (!a0->type) {
            nf_ignore(f->d, a0->name, "not numbers");
            continue;
        }
        if (a0->ncomp > FRAME_ARRAY_MAX_COMPONENTS || a0->ncomp == 0) {
            nf_ignore(f->d, a0->name, a0->ncomp ? "more than 9 components" : "no components");
            continue;
        }
        int rc = 0;
        for (uint32_t p = 0; p < f->npieces && !rc; p++) {
            const xa_arr *a = p ? find(f, p, SEC_POINTDATA, a0->name) : a0;
            if (a && a->ncomp == a0->ncomp && a->type)
                rc = plausible(f, a, app_len, a->ncomp * f->piece_n[p]);
        }
        if (rc)
            return rc;
        double *v = xmalloc_array(f->total ? a0->ncomp * f->total : 1, sizeof *v);
        uint64_t base = 0;
        for (uint32_t p = 0; p < f->npieces && !rc; base += f->piece_n[p], p++) {
            const xa_arr *a = p ? find(f, p, SEC_POINTDATA, a0->name) : a0;
            if (!a || a->ncomp != a0->ncomp || !a->type)
                rc = nf_fail(f->c, 0, "piece %u: PointData '%s' %s", p, a0->name,
                             a ? "differs from piece 0's" : "is missing (piece 0 has it)");
            else
                rc = decode(f, a, app, app_len, a->ncomp * f->piece_n[p], v + base * a0->ncomp);
        }
        if (!rc)
            rc = nf_vtk_point_array(f->d, f->c, a0->name, a0->ncomp, v);
        free(v);
        if (rc)
            return rc;
    }
    return 0;
}

/* FieldData's TimeValue (ParaView) or TIME, one tuple, is the frame's time. */
static void read_time(xa_file *f, const unsigned char *app, size_t app_len)
{
    for (uint32_t i = 0; i < f->narr && !f->d->has_time; i++) {
        const xa_arr *a = &f->arr[i];
        double t;
        if (a->section != SEC_FIELDDATA || !a->type || a->ncomp != 1 || a->tuples != 1 ||
            (strcmp(a->name, "TimeValue") != 0 && strcasecmp(a->name, "TIME") != 0))
            continue;
        char save[512];
        snprintf(save, sizeof save, "%s", f->c->err ? f->c->err : "");
        if (decode(f, a, app, app_len, 1, &t) == 0 && isfinite(t)) {
            f->d->time = t;
            f->d->has_time = 1;
        }
        if (f->c->err && f->c->errlen) /* a bad time is no reason to refuse the nodes */
            snprintf(f->c->err, f->c->errlen, "%s", save);
    }
}

static const unsigned char *find_bytes(const unsigned char *h, size_t hn, const char *n)
{
    size_t nn = strlen(n);
    for (size_t i = 0; hn >= nn && i <= hn - nn; i++)
        if (h[i] == (unsigned char)n[0] && memcmp(h + i, n, nn) == 0)
            return h + i;
    return NULL;
}

/* The XML of buf (up to AppendedData's start tag, when there is one) through expat; the
 * appended block (after its '_') in *app. */
static int parse_xml(xa_file *f, const unsigned char *buf, size_t len, const unsigned char **app,
                     size_t *app_len)
{
    size_t xml_len = len;
    const char *tail = NULL;
    *app = NULL;
    *app_len = 0;
    const unsigned char *ad = find_bytes(buf, len, "<AppendedData");
    if (ad) {
        const unsigned char *gt = memchr(ad, '>', (size_t)(buf + len - ad));
        const unsigned char *us = gt ? memchr(gt, '_', (size_t)(buf + len - gt)) : NULL;
        if (!us)
            return nf_fail(f->c, 0, "AppendedData without the '_' that starts its data");
        xml_len = (size_t)(gt + 1 - buf);
        tail = "</AppendedData></VTKFile>";
        *app = us + 1;
        const unsigned char *q = *app, *end = NULL;
        while ((q = find_bytes(q, (size_t)(buf + len - q), "</AppendedData>")) != NULL)
            end = q++;
        *app_len = (size_t)((end ? end : buf + len) - *app);
    }
    f->xp = XML_ParserCreate(NULL);
    XML_SetUserData(f->xp, f);
    XML_SetElementHandler(f->xp, on_start, on_end);
    XML_SetCharacterDataHandler(f->xp, on_text);
    int ok = 1;
    for (size_t off = 0; ok && !f->failed && off < xml_len;) {
        size_t n = xml_len - off > (1u << 30) ? (1u << 30) : xml_len - off;
        ok = XML_Parse(f->xp, (const char *)buf + off, (int)n, !tail && off + n == xml_len) ==
             XML_STATUS_OK;
        off += n;
    }
    if (ok && !f->failed && tail)
        ok = XML_Parse(f->xp, tail, (int)strlen(tail), 1) == XML_STATUS_OK;
    if (!ok && !f->failed) {
        nf_fail(f->c, (long)XML_GetCurrentLineNumber(f->xp), "not well-formed XML: %s",
                XML_ErrorString(XML_GetErrorCode(f->xp)));
        f->failed = 1;
    }
    XML_ParserFree(f->xp);
    f->xp = NULL;
    if (!f->failed && !f->npieces)
        return nf_fail(f->c, 0, "no Piece in the file (a VTK XML dataset has at least one)");
    return f->failed ? -EINVAL : 0;
}

int nf_parse_vtkxml(nf_data *d, const nf_ctx *c, const unsigned char *buf, size_t len)
{
    xa_file f;
    memset(&f, 0, sizeof f);
    f.c = c;
    f.d = d;
    const unsigned char *app;
    size_t app_len;
    int rc = parse_xml(&f, buf, len, &app, &app_len);
    if (!rc)
        rc = read_points(&f, app, app_len);
    if (!rc)
        rc = read_point_data(&f, app, app_len);
    if (!rc)
        read_time(&f, app, app_len);
    for (uint32_t i = 0; i < f.narr; i++)
        free(f.arr[i].text);
    free(f.arr);
    free(f.piece_n);
    d->frames = 1;
    return rc;
}
