/* ring_atomic.h: the one barrier and atomics header of the ring.
 *
 * Every access to a field that two processes touch at the same time goes through one of
 * these functions, and every call site carries a one-line comment naming the access it
 * pairs with (the liburing habit). Fields of that kind live in shared memory, are declared
 * with the ring_au32/ring_au64 types and carry the sh_ prefix (ring_layout.h), so that a
 * plain access to them stands out in review.
 *
 * The orderings are C11's: acquire/release for the publication edges of the seqlock and
 * of the header, relaxed for values whose ordering is provided by a fence or by a later
 * release, and sequentially consistent exchange and compare-and-swap for the sleeper handshake on
 * the futex word (each side stores to one location and then loads another, which needs a
 * full barrier on every CPU, x86 included).
 */
#ifndef BLOBCAST_RING_ATOMIC_H
#define BLOBCAST_RING_ATOMIC_H

#include <stdatomic.h>
#include <stdint.h>

typedef _Atomic uint32_t ring_au32;
typedef _Atomic uint64_t ring_au64;

/* Mapped shared memory must never fall back to a lock inside the process. */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "ring needs lock-free 32-bit atomics");
_Static_assert(ATOMIC_LLONG_LOCK_FREE == 2, "ring needs lock-free 64-bit atomics");
_Static_assert(sizeof(ring_au32) == 4 && sizeof(ring_au64) == 8, "ring atomics have plain size");

static inline uint32_t ring_load_acquire32(const ring_au32 *p)
{
    return atomic_load_explicit((ring_au32 *)p, memory_order_acquire);
}

static inline uint64_t ring_load_acquire64(const ring_au64 *p)
{
    return atomic_load_explicit((ring_au64 *)p, memory_order_acquire);
}

static inline uint32_t ring_load_relaxed32(const ring_au32 *p)
{
    return atomic_load_explicit((ring_au32 *)p, memory_order_relaxed);
}

static inline uint64_t ring_load_relaxed64(const ring_au64 *p)
{
    return atomic_load_explicit((ring_au64 *)p, memory_order_relaxed);
}

static inline uint32_t ring_load_seqcst32(const ring_au32 *p)
{
    return atomic_load_explicit((ring_au32 *)p, memory_order_seq_cst);
}

static inline void ring_store_release32(ring_au32 *p, uint32_t v)
{
    atomic_store_explicit(p, v, memory_order_release);
}

static inline void ring_store_release64(ring_au64 *p, uint64_t v)
{
    atomic_store_explicit(p, v, memory_order_release);
}

static inline void ring_store_relaxed32(ring_au32 *p, uint32_t v)
{
    atomic_store_explicit(p, v, memory_order_relaxed);
}

static inline void ring_store_relaxed64(ring_au64 *p, uint64_t v)
{
    atomic_store_explicit(p, v, memory_order_relaxed);
}

/* Sequentially consistent exchange; returns the old value. Wait-free. */
static inline uint32_t ring_exchange_seqcst32(ring_au32 *p, uint32_t v)
{
    return atomic_exchange_explicit(p, v, memory_order_seq_cst);
}

/* Sequentially consistent compare-and-swap, one attempt: 1 when *p was expect and is now v. */
static inline int ring_cas_seqcst32(ring_au32 *p, uint32_t expect, uint32_t v)
{
    return atomic_compare_exchange_strong_explicit(p, &expect, v, memory_order_seq_cst,
                                                   memory_order_seq_cst);
}

/* Orders the stores before it ahead of the stores after it (the writer's odd sequence
 * number ahead of the payload) and, on weakly ordered CPUs, emits the barrier for that. */
static inline void ring_fence_release(void)
{
    atomic_thread_fence(memory_order_release);
}

/* Orders the loads before it (the reader's payload copy) ahead of the loads after it. */
static inline void ring_fence_acquire(void)
{
    atomic_thread_fence(memory_order_acquire);
}

#endif
