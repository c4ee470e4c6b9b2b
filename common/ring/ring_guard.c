/* ring_guard.c: surviving a segment that someone shrinks while it is mapped.
 *
 * The problem. Anyone who may write a ring segment can ftruncate(2) it. Every page of a
 * mapping that then lies beyond the end of the file raises SIGBUS on the next touch, and
 * the default action kills the process: the producer, every reader, every viewer.
 *
 * The idea. One process-wide SIGBUS handler and a small table of the address ranges the
 * ring has mapped (producer segments, reader segments, the readers' page). A fault inside
 * a registered range is answered by putting a private zero page (MAP_ANONYMOUS |
 * MAP_FIXED) over the faulting page and marking the range lost; the handler returns, the
 * faulting load or store runs again on the private page and the program goes on. The code
 * that owns the range asks ring_guard_lost() after each access that matters and treats a
 * lost range as gone: a reader throws the copy away and reattaches, a producer makes a new
 * segment. A fault anywhere else is not ours: the previous disposition is restored and the
 * signal raised again, so a real bug still dies with SIGBUS.
 *
 * Why not sigsetjmp around each copy: jumping out of memcpy is safe, but the zero-copy
 * producer hands a slot pointer to its caller, who writes the frame there; a page swap
 * needs no cooperation from that caller. Why not fstat before each access: the file can
 * shrink between the check and the access; fstat is kept only at attach time.
 *
 * Signal safety: the handler reads the table through lock-free atomics and calls only
 * mmap, sigaction and raise (plain system calls on Linux). Threads: entries are claimed
 * with a compare-and-swap, so readers in several threads may register at once; a range is
 * removed by its owner before it unmaps it, and only its owner's thread touches it.
 */
#include "ring_layout.h"

#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#define RING_GUARD_MAX 256

struct guard_entry {
    atomic_uintptr_t lo, hi; /* [lo, hi); lo == 0: free */
    atomic_int lost;
};

static struct guard_entry guard_tab[RING_GUARD_MAX];
static struct sigaction guard_prev;
static atomic_int guard_state; /* 0 not installed, 1 installing, 2 installed */

static void guard_handler(int sig, siginfo_t *si, void *uc)
{
    uintptr_t a = (uintptr_t)si->si_addr;
    if (si->si_code > 0) { /* raised by the kernel for a fault, not sent by kill(2) */
        for (int i = 0; i < RING_GUARD_MAX; i++) {
            uintptr_t lo = atomic_load(&guard_tab[i].lo), hi = atomic_load(&guard_tab[i].hi);
            if (lo == 0 || a < lo || a >= hi)
                continue;
            uintptr_t page = a & ~(uintptr_t)(RING_PAGE - 1);
            void *p = mmap((void *)page, RING_PAGE, PROT_READ | PROT_WRITE,
                           MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
            if (p != MAP_FAILED) {
                atomic_store(&guard_tab[i].lost, 1);
                return;
            }
            break;
        }
    }
    /* Not ours: whoever handled SIGBUS before us, or the default death. */
    if ((guard_prev.sa_flags & SA_SIGINFO) && guard_prev.sa_sigaction) {
        guard_prev.sa_sigaction(sig, si, uc);
        return;
    }
    if (guard_prev.sa_handler != SIG_DFL && guard_prev.sa_handler != SIG_IGN) {
        guard_prev.sa_handler(sig);
        return;
    }
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigaction(SIGBUS, &dfl, NULL);
    raise(SIGBUS); /* pending until we return; a fault would simply fault again */
}

static void guard_install(void)
{
    int expect = 0;
    if (!atomic_compare_exchange_strong(&guard_state, &expect, 1)) {
        while (atomic_load(&guard_state) != 2) {
        } /* another thread is installing it: a few system calls */
        return;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_sigaction = guard_handler;
    sa.sa_flags = SA_SIGINFO | SA_RESTART;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGBUS, &sa, &guard_prev);
    atomic_store(&guard_state, 2);
}

int ring_guard_add(const void *p, size_t len)
{
    if (!p || len == 0)
        return -EINVAL;
    if (atomic_load(&guard_state) != 2)
        guard_install();
    uintptr_t lo = (uintptr_t)p;
    for (int i = 0; i < RING_GUARD_MAX; i++) {
        uintptr_t free_lo = 0;
        if (atomic_load(&guard_tab[i].lo) != 0)
            continue;
        /* hi first, while lo is still 0 (the handler skips the entry until lo is set) */
        if (!atomic_compare_exchange_strong(&guard_tab[i].hi, &free_lo, (uintptr_t)1))
            continue; /* hi == 1 marks "being claimed" */
        atomic_store(&guard_tab[i].lost, 0);
        atomic_store(&guard_tab[i].hi, lo + len);
        atomic_store(&guard_tab[i].lo, lo);
        return i;
    }
    return -ENOSPC;
}

int ring_guard_lost(int slot)
{
    if (slot < 0 || slot >= RING_GUARD_MAX)
        return 0;
    return atomic_load(&guard_tab[slot].lost);
}

void ring_guard_remove(int slot)
{
    if (slot < 0 || slot >= RING_GUARD_MAX)
        return;
    atomic_store(&guard_tab[slot].lo, 0);
    atomic_store(&guard_tab[slot].lost, 0);
    atomic_store(&guard_tab[slot].hi, 0);
}
