/* ring_shm.c: ring segments as files: names, creation, attachment, validation, liveness.
 *
 * The protocol that runs inside a segment is in ring.c; this file is about getting a
 * segment into place and onto a reader's screen safely.
 *
 * Creation never exposes a half-built segment. The producer builds the whole segment under
 * a private name outside the blobcast.* namespace (".blobcast-new.PID.RANDOM" in /dev/shm),
 * takes its producer lock, writes the header (ABI word last, release) and only then puts it
 * in place: link(2) when the name is free, rename(2) over it when the name holds a dead
 * producer's segment. So every segment a reader finds under "/blobcast.NAME" was complete
 * and locked when it appeared, and "nobody holds the lock" means exactly "its producer is
 * gone" (or it closed, which the state word says).
 *
 * The producer lock is an open-file-description write lock (fcntl F_OFD_SETLK) on the
 * segment itself. The kernel drops it when the last descriptor of that open file goes
 * away, which is when the producer dies however it dies; readers test for it with
 * F_OFD_GETLK, which neither takes nor waits for anything. A pid alone would not do (pids
 * are reused, and another user's pid cannot be probed). One caveat: a producer that forks
 * without exec shares its descriptor with the child, which then keeps the ring "live".
 *
 * Only a write lock counts. Anyone who may read the segment (others, with --mode 0644) may
 * also put a read lock on it, and F_OFD_GETLK reports a read lock as a conflict too; a read
 * lock is never the producer's, so "live" is "F_OFD_GETLK names a write lock", which needs
 * a descriptor open for writing: the owner, or the group with 0664. Write and read locks
 * cannot overlap, and the producer's covers the whole file, so a read lock found means no
 * producer lock is there.
 *
 * Replacing a dead segment: contenders for one name take a claim first, a write lock on
 * the file ".blobcast-claim.NAME" in /dev/shm, created 0600 and only accepted when it is
 * this user's (a read lock of another user's on the old segment could otherwise block a
 * write lock there forever). Holding the claim, a contender checks that the segment under
 * the name has no write lock (its producer is gone) and renames its own segment over it,
 * then unlinks the claim file and closes it. A contender that finds the claim taken, or a
 * write lock on the segment, answers -EEXIST: someone live holds, or is about to hold, the
 * name.
 *
 * Readers never trust the segment: first its owner and mode are checked (another user's
 * segment, or one others may write, could carry forged frames), then the header is copied
 * out with pread and validated against the file size from fstat; everything after that
 * uses the copy. Readers map the segment read-only; only page 1 (the futex word) is mapped
 * writable, and only when the reader may open the file read-write.
 */
#include "bc_clock.h"
#include "ring_layout.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

uint64_t ring_now_mono_ns(void)
{
    return bc_clock_ns(CLOCK_MONOTONIC);
}

int ring_proc_sample(int32_t pid, uint64_t start_ns, uint64_t *cpu_ticks, char *state)
{
    if (pid <= 0)
        return -ESRCH;
    char path[64], buf[1024];
    snprintf(path, sizeof path, "/proc/%ld/stat", (long)pid);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return errno == ENOENT ? -ESRCH : -errno;
    ssize_t n = read(fd, buf, sizeof buf - 1);
    close(fd);
    if (n <= 0)
        return -EIO;
    buf[n] = 0;
    /* "pid (comm) S ppid ...": comm may hold anything, so parse after its last ')' */
    const char *p = strrchr(buf, ')');
    char st = 0;
    unsigned long long utime = 0, stime = 0, started = 0;
    if (!p ||
        sscanf(p + 1,
               " %c %*s %*s %*s %*s %*s %*s %*s %*s %*s %*s %llu %llu %*s %*s %*s %*s %*s %*s %llu",
               &st, &utime, &stime, &started) != 4)
        return -EIO;
    /* the process must have started before the segment was made (a tick of slack) */
    long hz = sysconf(_SC_CLK_TCK);
    double boot = bc_clock_s(CLOCK_REALTIME) - bc_clock_s(CLOCK_BOOTTIME);
    if (hz > 0 && boot + (double)started / (double)hz > 1e-9 * (double)start_ns + 2.0 / (double)hz)
        return -ESRCH;
    *cpu_ticks = (uint64_t)utime + (uint64_t)stime;
    *state = st;
    return 0;
}

int ring_proc_stalled(int have_prev, uint64_t prev_ticks, int rc, uint64_t ticks, char state)
{
    if (rc || state == 'T' || state == 't' || state == 'Z' || state == 'X')
        return 1;
    return have_prev && ticks == prev_ticks;
}

int ring_name_valid(const char *name)
{
    if (!name)
        return 0;
    size_t n = 0;
    for (; name[n]; n++) {
        unsigned char c = (unsigned char)name[n];
        int ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                 c == '.' || c == '_' || c == '-';
        if (!ok || n >= RING_NAME_MAX)
            return 0;
    }
    return n >= 1;
}

const char *ring_name_resolve(const char *name, char *buf, size_t cap)
{
    if (!name || strcmp(name, RING_NAME_DEFAULT))
        return name;
    int n = snprintf(buf, cap, RING_NAME_DEFAULT "-%lu", (unsigned long)getuid());
    return n > 0 && (size_t)n < cap ? buf : name;
}

/* The shm_open name "/blobcast.NAME". */
static int shm_name(char *buf, size_t cap, const char *name)
{
    if (!ring_name_valid(name))
        return -EINVAL;
    int n = snprintf(buf, cap, "/" RING_SHM_PREFIX "%s", name);
    return n > 0 && (size_t)n < cap ? 0 : -EINVAL;
}

int ring_shm_path(char *buf, size_t cap, const char *name)
{
    if (!ring_name_valid(name))
        return -EINVAL;
    int n = snprintf(buf, cap, RING_SHM_DIR "/" RING_SHM_PREFIX "%s", name);
    return n > 0 && (size_t)n < cap ? 0 : -EINVAL;
}

int ring_shm_validate(const struct ring_shm_ident *id, uint32_t abi, uint64_t file_size,
                      ring_geom *g)
{
    if (id->magic != RING_MAGIC || id->byte_order != RING_BYTE_ORDER)
        return -EPROTO;
    if (abi >> 16 != RING_ABI_MAJOR)
        return -EPROTO;
    if (id->header_size < sizeof(struct ring_shm_header) || id->header_size > RING_PAGE)
        return -EPROTO;
    uint32_t shs = id->slot_header_size;
    if (shs < sizeof(struct ring_shm_slot) || shs > RING_PAGE || shs % RING_CACHE_LINE)
        return -EPROTO;
    uint32_t n = id->slots;
    if (n < RING_SLOTS_MIN || n > RING_SLOTS_MAX || (n & (n - 1)))
        return -EPROTO;
    if (id->max_payload == 0 || id->max_payload > RING_PAYLOAD_LIMIT)
        return -EPROTO;
    /* The stride is the slot header and the payload rounded up to a cache line, as every
     * producer writes it: a header whose payload bound disagrees with its stride (one of the
     * two damaged) is refused here, not at the first frame that exceeds the bound. Bounded
     * above so that slots * stride cannot overflow (2^16 * 2^31). */
    uint64_t st = id->slot_stride;
    if (st % RING_CACHE_LINE || st < shs + id->max_payload ||
        st >= shs + id->max_payload + RING_CACHE_LINE || st > RING_PAYLOAD_LIMIT * 2)
        return -EPROTO;
    uint64_t total = RING_SLOTS_OFFSET + (uint64_t)n * st;
    if (id->total_size != total || total > file_size || total > SIZE_MAX)
        return -EPROTO;
    if (id->epoch == 0)
        return -EPROTO;
    *g = (ring_geom){
        .abi_major = abi >> 16,
        .abi_minor = abi & 0xffffu,
        .slots = n,
        .mask = n - 1,
        .slot_header_size = shs,
        .stride = st,
        .max_payload = id->max_payload,
        .total_size = total,
        .epoch = id->epoch,
        .start_ns = id->start_ns,
        .pid = id->producer_pid,
    };
    return 0;
}

void ring_shm_detach(ring_segment *s)
{
    ring_guard_remove(s->guard_rw);
    ring_guard_remove(s->guard);
    if (s->readers)
        munmap(s->readers, RING_PAGE);
    if (s->base)
        munmap((void *)s->base, s->map_size);
    if (s->fd >= 0)
        close(s->fd);
    *s = (ring_segment){.fd = -1, .guard = -1, .guard_rw = -1};
}

/* The owner and mode test of ring_policy: 0, RING_E_OWNER or RING_E_MODE. */
static int policy_check(const ring_policy *pol, const struct stat *st)
{
    if (pol && pol->allow_owner)
        return 0;
    if (st->st_uid != geteuid() && st->st_uid != 0)
        return RING_E_OWNER;
    if ((st->st_mode & 07777) & ~(mode_t)RING_MODE_MAX)
        return RING_E_MODE;
    return 0;
}

int ring_shm_attach(ring_segment *s, const char *name, const ring_policy *pol, uid_t *uid,
                    mode_t *mode)
{
    char nm[RING_NAME_MAX + 16];
    *s = (ring_segment){.fd = -1, .guard = -1, .guard_rw = -1};
    int rc = shm_name(nm, sizeof nm, name);
    if (rc)
        return rc;
    int writable = 1;
    int fd = shm_open(nm, O_RDWR | O_CLOEXEC | O_NOFOLLOW, 0);
    if (fd < 0 && errno == EACCES) {
        writable = 0;
        fd = shm_open(nm, O_RDONLY | O_CLOEXEC | O_NOFOLLOW, 0);
    }
    if (fd < 0)
        return -errno;
    s->fd = fd;
    struct stat st;
    if (fstat(fd, &st) < 0) {
        rc = -errno;
        goto fail;
    }
    if (uid)
        *uid = st.st_uid;
    if (mode)
        *mode = st.st_mode & 07777;
    /* Whose it is decides before anything is mapped or read. */
    rc = policy_check(pol, &st);
    if (rc)
        goto fail;
    if (!S_ISREG(st.st_mode) || st.st_size < (off_t)RING_SLOTS_OFFSET) {
        rc = -EPROTO;
        goto fail;
    }
    s->dev = st.st_dev;
    s->ino = st.st_ino;

    /* The header by pread, not through a mapping: a file shrunk since fstat gives a short
     * read here, not SIGBUS. No ordering is needed: a segment is put under its name only
     * once complete (ring_shm_create), so the ABI word and the ident are final. */
    struct ring_shm_header h;
    ssize_t got = pread(fd, &h, sizeof h, 0);
    if (got != (ssize_t)sizeof h) {
        rc = got < 0 ? -errno : -EPROTO;
        goto fail;
    }
    uint32_t abi;
    memcpy(&abi, &h.sh_abi, sizeof abi);
    rc = ring_shm_validate(&h.id, abi, (uint64_t)st.st_size, &s->g);
    if (rc)
        goto fail;

    /* No MAP_POPULATE here: a lying (sparse, huge) segment must not make readers allocate. */
    void *base = mmap(NULL, (size_t)s->g.total_size, PROT_READ, MAP_SHARED, fd, 0);
    if (base == MAP_FAILED) {
        rc = -errno;
        goto fail;
    }
    s->base = base;
    s->map_size = (size_t)s->g.total_size;
    s->guard = ring_guard_add(s->base, s->map_size);
    s->readers_ro = (const struct ring_shm_readers *)(s->base + RING_READERS_OFFSET);
    if (writable && sysconf(_SC_PAGESIZE) == RING_PAGE) {
        void *rp =
            mmap(NULL, RING_PAGE, PROT_READ | PROT_WRITE, MAP_SHARED, fd, RING_READERS_OFFSET);
        if (rp != MAP_FAILED) {
            s->readers = rp;
            s->guard_rw = ring_guard_add(rp, RING_PAGE);
        }
    }
    return 0;
fail:
    ring_shm_detach(s);
    return rc;
}

int ring_shm_lost(const ring_segment *s)
{
    return ring_guard_lost(s->guard) || ring_guard_lost(s->guard_rw);
}

/* lstat of the file under the name (the name itself, not what a link would point to). */
static int name_stat(const char *name, struct stat *st)
{
    char path[sizeof RING_SHM_DIR + sizeof RING_SHM_PREFIX + RING_NAME_MAX + 2];
    int rc = ring_shm_path(path, sizeof path, name);
    if (rc)
        return rc;
    return lstat(path, st) < 0 ? -errno : 0;
}

int ring_name_owner(const char *name, uid_t *uid, mode_t *mode)
{
    struct stat st;
    int rc = name_stat(name, &st);
    if (rc)
        return rc;
    if (uid)
        *uid = st.st_uid;
    if (mode)
        *mode = st.st_mode & 07777;
    return 0;
}

static int lock_ofd(int fd, int cmd, struct flock *fl)
{
    *fl = (struct flock){.l_type = F_WRLCK, .l_whence = SEEK_SET, .l_start = 0, .l_len = 0};
    return fcntl(fd, cmd, fl);
}

int ring_shm_lock_held(int fd)
{
    struct flock fl;
    if (lock_ofd(fd, F_OFD_GETLK, &fl) < 0)
        return -errno;
    /* a read lock is a reader's (anyone who may read the file may take one): not proof */
    return fl.l_type == F_WRLCK;
}

int ring_shm_same_file(const char *name, dev_t dev, ino_t ino)
{
    struct stat st;
    int rc = name_stat(name, &st);
    if (rc)
        return rc;
    return st.st_dev == dev && st.st_ino == ino;
}

#define RING_CLAIM_PREFIX ".blobcast-claim."

/* Takes the claim on name (see the essay): a descriptor holding the write lock on this
 * user's claim file, -EEXIST when another contender holds it, RING_E_CLAIM when the file
 * there is not this user's regular file, or -errno. */
static int claim_take(const char *name, char *path, size_t cap)
{
    if (!ring_name_valid(name))
        return -EINVAL;
    snprintf(path, cap, RING_SHM_DIR "/" RING_CLAIM_PREFIX "%s", name);
    for (int attempt = 0; attempt < 16; attempt++) {
        int fd = open(path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK, 0600);
        if (fd < 0)
            return errno == EACCES || errno == ELOOP || errno == EPERM ? RING_E_CLAIM : -errno;
        struct stat st;
        struct flock fl;
        if (fstat(fd, &st) < 0 || !S_ISREG(st.st_mode) || st.st_uid != geteuid()) {
            close(fd);
            return RING_E_CLAIM;
        }
        if (lock_ofd(fd, F_OFD_SETLK, &fl) < 0) {
            int e = errno;
            close(fd);
            return e == EAGAIN || e == EACCES ? -EEXIST : -e;
        }
        struct stat now;
        if (lstat(path, &now) == 0 && now.st_dev == st.st_dev && now.st_ino == st.st_ino)
            return fd;
        close(fd); /* its holder unlinked it after we opened it: take a fresh one */
    }
    return -EEXIST;
}

static void claim_drop(int fd, const char *path)
{
    unlink(path); /* while the lock is held: a contender that opened it sees it gone */
    close(fd);
}

/* Puts the complete, locked segment at tmp in place under name (see the essay). */
static int put_in_place(const char *tmp_path, const char *name)
{
    char path[sizeof RING_SHM_DIR + sizeof RING_SHM_PREFIX + RING_NAME_MAX + 2];
    char nm[RING_NAME_MAX + 16];
    if (ring_shm_path(path, sizeof path, name) || shm_name(nm, sizeof nm, name))
        return -EINVAL;
    for (int attempt = 0; attempt < 16; attempt++) {
        if (link(tmp_path, path) == 0)
            return 0;
        if (errno != EEXIST)
            return -errno;
        struct stat st;
        if (lstat(path, &st) == 0 && !S_ISREG(st.st_mode))
            return RING_E_NOTSEG; /* a directory, a link...: nothing a producer left */
        char claim[sizeof RING_SHM_DIR + sizeof RING_CLAIM_PREFIX + RING_NAME_MAX + 2];
        int cfd = claim_take(name, claim, sizeof claim);
        if (cfd < 0)
            return cfd;
        int old = shm_open(nm, O_RDONLY | O_CLOEXEC | O_NOFOLLOW, 0);
        if (old < 0) {
            int e = errno;
            claim_drop(cfd, claim);
            if (e == ENOENT)
                continue; /* it went away between link and open: try link again */
            return -e;
        }
        int held = ring_shm_lock_held(old);
        int same = fstat(old, &st) == 0 ? ring_shm_same_file(name, st.st_dev, st.st_ino) : 0;
        int rc = 0;
        if (held != 0)
            rc = held < 0 ? held : -EEXIST; /* its producer lives */
        else if (same == 1)
            rc = rename(tmp_path, path) == 0 ? 0 : -errno;
        close(old);
        claim_drop(cfd, claim);
        if (held != 0 || same == 1)
            return rc;
        /* replaced meanwhile by someone else: look again */
    }
    return -EEXIST;
}

#define RING_TMP_PREFIX ".blobcast-new."

/* Removes private segments that creators left behind when they died between creating and
 * putting them in place: unlocked (their creator is gone) and older than a minute (so not
 * one a creator made a moment ago and is about to lock). Best effort, errors ignored. */
static void sweep_stale_tmp(void)
{
    DIR *d = opendir(RING_SHM_DIR);
    if (!d)
        return;
    struct dirent *e;
    time_t now = time(NULL);
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, RING_TMP_PREFIX, strlen(RING_TMP_PREFIX)))
            continue;
        char nm[300];
        snprintf(nm, sizeof nm, "/%s", e->d_name);
        int fd = shm_open(nm, O_RDWR | O_CLOEXEC | O_NOFOLLOW, 0);
        if (fd < 0)
            continue;
        struct stat st;
        struct flock fl;
        if (fstat(fd, &st) == 0 && now - st.st_mtime > 60 && lock_ofd(fd, F_OFD_SETLK, &fl) == 0)
            shm_unlink(nm);
        close(fd);
    }
    closedir(d);
}

int ring_shm_create(ring_shm_created *c, const char *name, const struct ring_shm_ident *id,
                    mode_t mode)
{
    sweep_stale_tmp();
    uint64_t rnd = 0;
    if (getrandom(&rnd, sizeof rnd, 0) != (ssize_t)sizeof rnd)
        rnd = ring_now_mono_ns();
    char tmp_nm[64], tmp_path[96];
    snprintf(tmp_nm, sizeof tmp_nm, "/" RING_TMP_PREFIX "%ld.%016llx", (long)getpid(),
             (unsigned long long)rnd);
    snprintf(tmp_path, sizeof tmp_path, RING_SHM_DIR "%s", tmp_nm);

    *c = (ring_shm_created){.fd = -1};
    int fd = shm_open(tmp_nm, O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (fd < 0)
        return -errno;
    int rc = 0;
    struct flock fl;
    struct stat st;
    uint8_t *base = MAP_FAILED;
    /* fchmod, not the open mode: the umask must not narrow an explicit opts.mode. */
    /* The lock before the fchmod: once widened, others may open the file and lock it too. */
    if (lock_ofd(fd, F_OFD_SETLK, &fl) < 0 || fchmod(fd, mode) < 0 ||
        ftruncate(fd, (off_t)id->total_size) < 0 || fstat(fd, &st) < 0) {
        rc = -errno;
        goto fail;
    }
    /* Reserve the memory now: a full /dev/shm is -ENOSPC here, not SIGBUS in a later publish. */
    rc = posix_fallocate(fd, 0, (off_t)id->total_size);
    if (rc) {
        rc = -rc;
        goto fail;
    }
    /* MAP_POPULATE: the first lap of frames should not pay the page faults. */
    base = mmap(NULL, (size_t)id->total_size, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, fd,
                0);
    if (base == MAP_FAILED) {
        rc = -errno;
        goto fail;
    }
    /* ftruncate zero-filled everything: every slot's sh_seq is 0 ("never written"). */
    struct ring_shm_header *h = (struct ring_shm_header *)base;
    memcpy(&h->id, id, sizeof *id);
    /* no reader can see the segment yet: relaxed; published by the sh_abi release below */
    ring_store_relaxed64(&h->sh_head, RING_HEAD_NONE);
    ring_store_relaxed64(&h->sh_heartbeat_ns, ring_now_mono_ns()); /* same */
    ring_store_relaxed32(&h->sh_state, RING_SHM_RUNNING);          /* same */
    /* pairs with the acquire load of sh_abi in ring_shm_attach: ident complete before it */
    ring_store_release32(&h->sh_abi, RING_ABI_WORD);

    rc = put_in_place(tmp_path, name);
    if (rc)
        goto fail;
    unlink(tmp_path); /* after link(2) the private name is just an extra one */
    *c = (ring_shm_created){.fd = fd,
                            .base = base,
                            .size = (size_t)id->total_size,
                            .dev = st.st_dev,
                            .ino = st.st_ino,
                            .guard = ring_guard_add(base, (size_t)id->total_size)};
    return 0;
fail:
    if (base != MAP_FAILED)
        munmap(base, (size_t)id->total_size);
    close(fd);
    unlink(tmp_path);
    return rc;
}

int ring_list(int (*fn)(const char *name, void *ctx), void *ctx)
{
    if (!fn)
        return -EINVAL;
    DIR *d = opendir(RING_SHM_DIR);
    if (!d)
        return -errno;
    const size_t plen = strlen(RING_SHM_PREFIX);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (strncmp(e->d_name, RING_SHM_PREFIX, plen) || !ring_name_valid(e->d_name + plen))
            continue;
        if (fn(e->d_name + plen, ctx))
            break;
    }
    closedir(d);
    return 0;
}

int ring_info_get(const char *name, ring_info *out)
{
    return ring_info_get_opts(name, out, NULL);
}

int ring_info_get_opts(const char *name, ring_info *out, const ring_reader_opts *opts)
{
    if (!out || !ring_name_valid(name))
        return -EINVAL;
    ring_segment s;
    ring_policy pol = {.allow_owner = opts && opts->allow_owner};
    uid_t uid = 0;
    mode_t mode = 0;
    int rc = ring_shm_attach(&s, name, &pol, &uid, &mode);
    if (rc == RING_E_OWNER || rc == RING_E_MODE) {
        *out = (ring_info){.owner_uid = uid, .mode = mode};
        snprintf(out->name, sizeof out->name, "%s", name);
    }
    if (rc)
        return rc;
    const struct ring_shm_header *h = ring_seg_header(&s);
    ring_info in = {.owner_uid = uid, .mode = mode};
    snprintf(in.name, sizeof in.name, "%s", name);
    /* pairs with the release store of sh_state in ring_writer_destroy */
    if (ring_load_acquire32(&h->sh_state) == RING_SHM_CLOSED)
        in.state = RING_CLOSED;
    else
        in.state = ring_shm_lock_held(s.fd) == 1 ? RING_LIVE : RING_DEAD;
    in.abi_major = s.g.abi_major;
    in.abi_minor = s.g.abi_minor;
    in.epoch = s.g.epoch;
    in.producer_pid = s.g.pid;
    in.producer_start_ns = s.g.start_ns;
    in.slots = s.g.slots;
    in.max_payload = (size_t)s.g.max_payload;
    in.segment_size = (size_t)s.g.total_size;
    /* pairs with the release store of sh_head in ring_writer_commit */
    uint64_t head = ring_load_acquire64(&h->sh_head);
    in.frames_published = head + 1; /* RING_HEAD_NONE + 1 == 0 */
    /* informational: no ordering needed beyond atomicity */
    uint64_t hb = ring_load_relaxed64(&h->sh_heartbeat_ns);
    uint64_t now = ring_now_mono_ns();
    in.heartbeat_age_ns = now > hb ? now - hb : 0;
    if (in.state == RING_LIVE && in.heartbeat_age_ns > RING_STALL_NS) {
        /* slow or stopped? two looks at the process, 300 ms apart */
        uint64_t t0 = 0, t1 = 0;
        char s0 = 0, s1 = 0;
        int r0 = ring_proc_sample(s.g.pid, s.g.start_ns, &t0, &s0);
        if (!r0 && s0 != 'T' && s0 != 't') {
            struct timespec ts = {0, 300000000L};
            nanosleep(&ts, NULL);
            r0 = ring_proc_sample(s.g.pid, s.g.start_ns, &t1, &s1);
            s0 = s1;
        }
        in.stalled = ring_proc_stalled(!r0, t0, r0, r0 ? t0 : t1, s0);
    }
    if (head != RING_HEAD_NONE) {
        const struct ring_shm_slot *sl = ring_seg_slot(&s, head);
        /* pairs with the release store of the even sh_seq in ring_writer_commit */
        uint64_t seq = ring_load_acquire64(&sl->sh_seq);
        uint64_t len = ring_load_relaxed64(&sl->sh_len); /* ordered by the acquire above */
        if (seq == 2 * head + 2) {
            if (len > s.g.max_payload)
                rc = -EPROTO;
            else
                in.last_frame_size = (size_t)len;
        }
    }
    if (rc == 0 && ring_shm_lost(&s))
        rc = RING_E_SHRUNK; /* what was read may be zeros from the guard's pages */
    ring_shm_detach(&s);
    if (rc == 0)
        *out = in;
    return rc;
}
