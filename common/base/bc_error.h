/* bc_error.h: the registry of error codes. A library function returns 0, -errno, or a code
 * of its module's own; each module states its codes once, in an X-macro table
 * X(NAME, VALUE, "message") beside its API (frame.h, geom.h, ring.h, dump.h, sph.h), from
 * which its enum and its *_strerror come. The own codes of module M lie in M's range
 * (BC_ERR_BASE(M) - 1 down to BC_ERR_BASE(M) - 999) and nowhere else; -errno codes lie
 * above all ranges (errno values stay below 1000). BC_ERROR_CHECK asserts at compile time
 * that every code of a table is 0, a -errno, or in its module's range, so no two modules'
 * codes can collide; within a table the strerror switch refuses duplicate values. */
#ifndef BLOBCAST_BC_ERROR_H
#define BLOBCAST_BC_ERROR_H

/* The ranges, one per module that has codes of its own: the owner and its first code. */
#define BC_ERR_FRAME 1 /* common/wire/frame.h: -1001 ... */
#define BC_ERR_DUMP 2  /* common/files/dump.h: -2001 ... */
#define BC_ERR_RING 3  /* common/ring/ring.h: -3001 ... */
#define BC_ERR_GEOM 4  /* common/wire/geom.h: -4001 ... */
#define BC_ERR_SPH 5   /* sim/sph.h: -5001 ... */

#define BC_ERR_BASE(m) (-1000 * (m))
#define BC_ERRNO_MAX 1000 /* every -errno lies in (-BC_ERRNO_MAX, 0) */

/* 1 when code v belongs to module m's range. */
#define BC_ERR_IN(m, v) ((v) < BC_ERR_BASE(m) && (v) > BC_ERR_BASE(m) - 1000)
/* The module whose range holds v (BC_ERR_FRAME ...), or 0 for 0 and -errno codes. */
static inline int bc_error_module(int v)
{
    return v <= -BC_ERRNO_MAX ? -v / 1000 : 0;
}

/* X-macro helpers: the enum's entries, the strerror switch's cases, the range checks. */
#define BC_ERROR_ENUM(name, value, msg) name = value,
#define BC_ERROR_CASE(name, value, msg)                                                            \
    case name:                                                                                     \
        return msg;
#define BC_ERROR_CHECK(m, name, value)                                                             \
    _Static_assert((value) == 0 || ((value) < 0 && (value) > -BC_ERRNO_MAX) ||                     \
                       BC_ERR_IN(m, value),                                                        \
                   #name " lies outside its module's range (bc_error.h)");

#endif
