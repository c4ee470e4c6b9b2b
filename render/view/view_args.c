/* view_args.c: the command line of blobcast-view.
 *
 * Every option is checked here, before any GL or shared memory is touched, so that a bad
 * command line costs nothing and prints exactly one line naming the option. Numbers are
 * parsed in full (trailing garbage is an error) and range-checked.
 */
#include "view.h"

#include "cli.h"

#include "nodefile.h"
#include "ring.h"

#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void view_usage(FILE *f, const char *argv0)
{
    fprintf(f,
            "usage: %s (--ring NAME | --replay FILE | --nodes FILE) [options]\n"
            "Ray casts the implicit surface of node frames (GL). Windowed when a display is\n"
            "available, else headless (EGL); headless runs write files with --out.\n"
            "\n"
            "input:\n"
            "  --ring NAME          live frames from the shared-memory ring NAME\n"
            "  --allow-owner        ring: accept a ring owned by another user (not root) or one\n"
            "                       others may write (refused by default: forged frames)\n"
            "  --replay FILE        frames from a dump (--loop, --from K)\n"
            "  --loop               replay: start again after the last frame\n"
            "  --from K             replay: start at frame index K (default 0)\n"
            "  --nodes FILE         a node file: CSV (a header row naming x,y,z[,radius,...], or\n"
            "                       x,y,z[,R[,s]]), PLY, legacy VTK or XYZ (docs/formats.md)\n"
            "  --frame K            node file with a frame column: load frame K (default first)\n"
            "  --threshold T        node file: iso threshold (default: file header, else 0.5)\n"
            "  --radius R           node file: support radius (default: the file's, else 2x the\n"
            "                       median nearest-neighbour spacing, printed)\n"
            "  --max-memory GIB     refuse frames estimated to need more (default 4)\n"
            "ray caster:\n"
            "  --field bounded|classic      field (default bounded)\n"
            "  --solver newton|safe         root finder (default safe)\n"
            "  --iters N                    iterations 1..64 (default 8)\n"
            "  --sum exact|knn|ambient|brute  terms summed (default exact)\n"
            "  --k N                        neighbours for knn, 1..64 (default 16)\n"
            "  --ambient RES                ambient grid per axis, 8..512 (default 64)\n"
            "  --cull | --no-cull           skip boxes proven inside the surface (default: on for\n"
            "                               --nodes in a window or with --frames N > 1; off for\n"
            "                               one frame, --ring and --replay: the proof costs\n"
            "                               seconds of CPU on a fluid frame, once per scene)\n",
            argv0);
    fputs(/* in two pieces: C99 promises string literals of 4095 bytes only */
          "picture:\n"
          "  --shading water|glossy|flat|attr|normal   (default water: translucent, absorbs\n"
          "                       with thickness, reflects sky and floor; 3-4x the cost)\n"
          "  --cmap viridis|diverging     colour map of --shading attr (default viridis)\n"
          "  --attr-range LO,HI   fixed colour range (default: running range over the frames)\n"
          "  --legend             draw the colour bar with quantity and unit (--shading attr)\n"
          "  --color-by NAME      colour by this array: speed (|velocity|, the default when the\n"
          "                       frame has velocity), density, pressure, any array a file\n"
          "                       brought, NAME[k] for one component; implies --shading attr\n"
          "                       unless --shading is given; the A key cycles in a window\n"
          "  --no-scene           do not draw floor, tank and obstacles around the fluid\n"
          "camera:\n"
          "  --eye X,Y,Z --at X,Y,Z --up X,Y,Z --fov DEG   (default: frame the fluid and "
          "obstacles)\n"
          "  --size WxH           image or window size (default 640x480)\n"
          "context:\n"
          "  --backend auto|glfw|egl|osmesa   (default auto: a window when DISPLAY or\n"
          "                       WAYLAND_DISPLAY is set and GLFW works, else egl)\n"
          "  --debug              GL debug context, messages on stderr\n"
          "headless:\n"
          "  --frames N           frames to render (0 = until interrupted; default: 1 for\n"
          "                       --nodes, all for --replay, 0 for --ring)\n"
          "  --out DIR            write DIR/frame_00000.png ... (DIR is created)\n"
          "  --number count|source  file numbers: frames rendered in this run, or the source's\n"
          "                       frame (dump index, ring seq); default source for --replay\n"
          "  --video FILE         pipe the frames to ffmpeg (FILE.mp4, .mkv, .webm ...), spaced\n"
          "                       by simulation time x --time-scale S (default 5: a simulated\n"
          "                       second lasts 5 s), written at --video-fps F (default 30);\n"
          "                       or --fps N: every frame 1/N s. FILE is checked first\n"
          "  --write LIST         also depth,normal,mask: depth_K.pfm (t, 0 = no hit),\n"
          "                       normal_K.pfm (3 channels), mask_K.png (255 = hit)\n"
          "  --stats FILE         per-frame CSV: frame,seq,nodes,ms_wall,ms_prep,ms_gl,fragments,\n"
          "                       boxes_drawn,boxes_culled,mean_iters (ms: wall clock until the\n"
          "                       frame's pixels are complete; prep = CPU, gl = the rest), then\n"
          "                       ms_fetch,ms_out,ms_wait,ms_period (the frame's whole period:\n"
          "                       fetch + render + files + waiting for the producer), cpu_ms\n"
          "                       (the viewer's CPU over the period) and the GL parts\n"
          "                       ms_setup..ms_compose, cpu_setup..cpu_compose (--breakdown)\n"
          "  --breakdown          time every GL pass on its own (a glFinish after each: a\n"
          "                       little slower) for the parts in --stats\n"
          "  --timeout S          ring: give up after S s without a new frame, the first one\n"
          "                       included (default 30 headless; a window waits unless given)\n"
          "  --mesh-out FILE      write each frame's surface (.ply or .obj) by marching cubes,\n"
          "                       clipped to the frame's domain (the tank): FILE with %05d\n"
          "                       gets one file per frame, else the first frame only;\n"
          "                       --mc-res N (default 128); --frames N limits the count\n"
          "  --vdb-out FILE.vdb   write each frame's field as an OpenVDB narrow-band level set\n"
          "                       (Blender, Houdini), sampled from the exact field: FILE with\n"
          "                       %05d gets one file per frame, else the first frame only;\n"
          "                       --vdb-voxel S sets the voxel edge (default R/4)\n"
          "  --quiet              no progress line\n"
          "  --help               this text\n"
          "\n"
          "window keys: drag left = orbit, right/middle = pan, scroll = zoom; F field,\n"
          "S solver, M sum mode, C culling, N shading, G scene on/off, L legend, A colour-by\n"
          "array, R reset camera,\n"
          "space pause,\n"
          "left/right step (replay), Q or Esc quit.\n",
          f);
}

static int fail(const char *argv0, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static int fail(const char *argv0, const char *fmt, ...)
{
    fprintf(stderr, "%s: ", argv0);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return -1;
}

/* Looks s up in names[0..n); returns the index or -1. */
static int pick(const char *s, const char *const *names, int n)
{
    for (int i = 0; i < n; i++)
        if (strcmp(s, names[i]) == 0)
            return i;
    return -1;
}

static int parse_write(const char *s, int *bits)
{
    char buf[128];
    if (strlen(s) >= sizeof buf || !*s)
        return -EINVAL;
    strcpy(buf, s);
    *bits = 0;
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        if (strcmp(t, "depth") == 0)
            *bits |= VIEW_WRITE_DEPTH;
        else if (strcmp(t, "normal") == 0)
            *bits |= VIEW_WRITE_NORMAL;
        else if (strcmp(t, "mask") == 0)
            *bits |= VIEW_WRITE_MASK;
        else
            return -EINVAL;
    }
    return 0;
}

enum {
    O_RING = 256,
    O_REPLAY,
    O_LOOP,
    O_FROM,
    O_NODES,
    O_THRESHOLD,
    O_RADIUS,
    O_FIELD,
    O_SOLVER,
    O_ITERS,
    O_SUM,
    O_K,
    O_AMBIENT,
    O_CULL,
    O_NOCULL,
    O_SHADING,
    O_CMAP,
    O_ATTR_RANGE,
    O_LEGEND,
    O_COLOR_BY,
    O_VDB,
    O_VDB_VOXEL,
    O_NO_SCENE,
    O_EYE,
    O_AT,
    O_UP,
    O_FOV,
    O_SIZE,
    O_BACKEND,
    O_DEBUG,
    O_FRAMES,
    O_OUT,
    O_WRITE,
    O_STATS,
    O_TIMEOUT,
    O_MESH,
    O_MCRES,
    O_QUIET,
    O_BREAKDOWN,
    O_ALLOW_OWNER,
    O_FRAME,
    O_MAXMEM,
    O_NUMBER,
    O_VIDEO,
    O_FPS,
    O_VIDEO_FPS,
    O_TIME_SCALE,
    O_HELP
};

/* The defaults every option starts from. */
static void view_config_defaults(view_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->rc = rc_opts_default();
    cfg->field = RC_FIELD_BOUNDED;
    cfg->threshold = -1.0f;
    cfg->radius = -1.0f;
    cfg->node_frame = -1;
    cfg->max_mem_gib = 4.0;
    cfg->number_source = -1;
    cfg->width = 640;
    cfg->height = 480;
    cfg->backend = GLCTX_AUTO;
    cfg->frames = -1;
    cfg->timeout_s = 30.0;
    cfg->rc.shading = RC_SHADE_WATER;
    cfg->mc_res = 128;
    cfg->up[1] = 1.0;
}

/* What no single option can check: one input, and the options that apply to only some. */
static int view_args_check(view_config *cfg, const char *argv0, int inputs, int cull_set)
{
    if (inputs != 1)
        return fail(argv0, "%s",
                    inputs ? "give only one of --ring, --replay, --nodes"
                           : "no input: give --ring NAME, --replay FILE or --nodes FILE");
    if ((cfg->loop || cfg->from) && cfg->input != VIEW_IN_REPLAY)
        return fail(argv0, "--loop and --from need --replay");
    if ((cfg->threshold > 0 || cfg->radius > 0) && cfg->input != VIEW_IN_NODES)
        return fail(argv0, "--threshold and --radius apply to --nodes (frames carry their own)");
    if (cfg->write && !cfg->out_dir)
        return fail(argv0, "--write needs --out DIR");
    if (cfg->node_frame >= 0 && cfg->input != VIEW_IN_NODES)
        return fail(argv0, "--frame applies to --nodes (for a dump use --from)");
    if ((cfg->fps > 0 || cfg->video_fps > 0 || cfg->time_scale > 0) && !cfg->video)
        return fail(argv0, "--fps, --video-fps and --time-scale need --video FILE");
    if (cfg->fps > 0 && cfg->time_scale > 0)
        return fail(argv0, "--fps (each frame 1/N s) and --time-scale do not go together");
    if (cfg->video && cfg->mesh_out)
        return fail(argv0, "--video and --mesh-out do not go together");
    if (cfg->vdb_out && (cfg->video || cfg->mesh_out))
        return fail(argv0, "--vdb-out goes with neither --video nor --mesh-out");
    if (cfg->vdb_voxel > 0 && !cfg->vdb_out)
        return fail(argv0, "--vdb-voxel needs --vdb-out FILE");
    if (cfg->number_source < 0)
        cfg->number_source = cfg->input == VIEW_IN_REPLAY;
    if (cfg->up_set && !(fabs(cfg->up[0]) + fabs(cfg->up[1]) + fabs(cfg->up[2]) > 0))
        return fail(argv0, "--up: the zero vector has no direction");
    /* Interior culling is proven once per scene and cached; view_run turns it on for a
     * node file drawn again and again (a window, --frames N > 1). */
    cfg->cull_auto = !cull_set;
    return 0;
}

int view_args_parse(view_config *cfg, int argc, char **argv)
{
    static const struct option longopts[] = {
        {"ring", required_argument, 0, O_RING},
        {"replay", required_argument, 0, O_REPLAY},
        {"loop", no_argument, 0, O_LOOP},
        {"from", required_argument, 0, O_FROM},
        {"nodes", required_argument, 0, O_NODES},
        {"threshold", required_argument, 0, O_THRESHOLD},
        {"radius", required_argument, 0, O_RADIUS},
        {"field", required_argument, 0, O_FIELD},
        {"solver", required_argument, 0, O_SOLVER},
        {"iters", required_argument, 0, O_ITERS},
        {"sum", required_argument, 0, O_SUM},
        {"k", required_argument, 0, O_K},
        {"ambient", required_argument, 0, O_AMBIENT},
        {"cull", no_argument, 0, O_CULL},
        {"no-cull", no_argument, 0, O_NOCULL},
        {"shading", required_argument, 0, O_SHADING},
        {"cmap", required_argument, 0, O_CMAP},
        {"attr-range", required_argument, 0, O_ATTR_RANGE},
        {"legend", no_argument, 0, O_LEGEND},
        {"color-by", required_argument, 0, O_COLOR_BY},
        {"vdb-out", required_argument, 0, O_VDB},
        {"vdb-voxel", required_argument, 0, O_VDB_VOXEL},
        {"colour-by", required_argument, 0, O_COLOR_BY},
        {"no-scene", no_argument, 0, O_NO_SCENE},
        {"eye", required_argument, 0, O_EYE},
        {"at", required_argument, 0, O_AT},
        {"up", required_argument, 0, O_UP},
        {"fov", required_argument, 0, O_FOV},
        {"size", required_argument, 0, O_SIZE},
        {"backend", required_argument, 0, O_BACKEND},
        {"debug", no_argument, 0, O_DEBUG},
        {"frames", required_argument, 0, O_FRAMES},
        {"out", required_argument, 0, O_OUT},
        {"write", required_argument, 0, O_WRITE},
        {"stats", required_argument, 0, O_STATS},
        {"timeout", required_argument, 0, O_TIMEOUT},
        {"mesh-out", required_argument, 0, O_MESH},
        {"mc-res", required_argument, 0, O_MCRES},
        {"quiet", no_argument, 0, O_QUIET},
        {"breakdown", no_argument, 0, O_BREAKDOWN},
        {"allow-owner", no_argument, 0, O_ALLOW_OWNER},
        {"frame", required_argument, 0, O_FRAME},
        {"max-memory", required_argument, 0, O_MAXMEM},
        {"number", required_argument, 0, O_NUMBER},
        {"video", required_argument, 0, O_VIDEO},
        {"fps", required_argument, 0, O_FPS},
        {"video-fps", required_argument, 0, O_VIDEO_FPS},
        {"time-scale", required_argument, 0, O_TIME_SCALE},
        {"help", no_argument, 0, O_HELP},
        {0, 0, 0, 0},
    };
    static const char *const fields[] = {"bounded", "classic"};
    static const char *const solvers[] = {"newton", "safe"};
    static const char *const sums[] = {"exact", "knn", "ambient", "brute"};
    static const char *const shadings[] = {"glossy", "flat", "attr", "normal", "water"};
    const char *argv0 = "blobcast-view";

    view_config_defaults(cfg);

    opterr = 0;
    optind = 1;
    int shading_set = 0;
    int c, inputs = 0, cull_set = 0;
    long l;
    double d;
    while ((c = getopt_long(argc, argv, ":", longopts, NULL)) != -1) {
        const char *a = optarg;
        int i;
        switch (c) {
        case O_RING:
            if (!ring_name_valid(a))
                return fail(argv0, "--ring: bad name '%s' (want [A-Za-z0-9._-]{1,64})", a);
            cfg->ring = a;
            cfg->input = VIEW_IN_RING;
            inputs++;
            break;
        case O_REPLAY:
            cfg->replay = a;
            cfg->input = VIEW_IN_REPLAY;
            inputs++;
            break;
        case O_NODES:
            cfg->nodes = a;
            cfg->input = VIEW_IN_NODES;
            inputs++;
            break;
        case O_LOOP:
            cfg->loop = 1;
            break;
        case O_ALLOW_OWNER:
            cfg->ring_allow_owner = 1;
            break;
        case O_FROM:
            if (cli_parse_long(a, 0, LONG_MAX, &l))
                return fail(argv0, "--from: expected a frame index >= 0, got '%s'", a);
            cfg->from = (uint64_t)l;
            break;
        case O_THRESHOLD:
            if (cli_parse_double(a, 1e-9, 1e9, &d))
                return fail(argv0, "--threshold: expected a number > 0, got '%s'", a);
            cfg->threshold = (float)d;
            break;
        case O_RADIUS:
            if (cli_parse_double(a, 1e-9, 1e9, &d))
                return fail(argv0, "--radius: expected a number > 0, got '%s'", a);
            cfg->radius = (float)d;
            break;
        case O_FIELD:
            if ((i = pick(a, fields, 2)) < 0)
                return fail(argv0, "--field: expected bounded or classic, got '%s'", a);
            cfg->field = (rc_field)i;
            cfg->field_set = 1;
            break;
        case O_SOLVER:
            if ((i = pick(a, solvers, 2)) < 0)
                return fail(argv0, "--solver: expected newton or safe, got '%s'", a);
            cfg->rc.solver = (rc_solver)i;
            break;
        case O_SUM:
            if ((i = pick(a, sums, 4)) < 0)
                return fail(argv0, "--sum: expected exact, knn, ambient or brute, got '%s'", a);
            cfg->rc.sum = (rc_sum)i;
            break;
        case O_SHADING:
            if ((i = pick(a, shadings, RC_SHADE_COUNT)) < 0)
                return fail(argv0,
                            "--shading: expected water, glossy, flat, attr or normal, got '%s'", a);
            cfg->rc.shading = (rc_shading)i;
            shading_set = 1;
            break;
        case O_ITERS:
            if (cli_parse_long(a, 1, 64, &l))
                return fail(argv0, "--iters: expected 1..64, got '%s'", a);
            cfg->rc.iters = (int)l;
            break;
        case O_K:
            if (cli_parse_long(a, 1, 64, &l))
                return fail(argv0, "--k: expected 1..64, got '%s'", a);
            cfg->rc.knn_k = (int)l;
            break;
        case O_AMBIENT:
            if (cli_parse_long(a, 8, 512, &l))
                return fail(argv0, "--ambient: expected 8..512, got '%s'", a);
            cfg->rc.ambient_res = (int)l;
            break;
        case O_CULL:
            cfg->rc.cull_interior = 1;
            cull_set = 1;
            break;
        case O_NOCULL:
            cfg->rc.cull_interior = 0;
            cull_set = 1;
            break;
        case O_CMAP:
            if ((i = rc_cmap_parse(a)) < 0)
                return fail(argv0, "--cmap: expected viridis or diverging, got '%s'", a);
            cfg->cmap = i;
            break;
        case O_ATTR_RANGE: {
            char *comma = strchr(a, ',');
            char lo_s[64];
            size_t n = comma ? (size_t)(comma - a) : 0;
            if (!comma || n >= sizeof lo_s)
                return fail(argv0, "--attr-range: expected LO,HI with LO < HI, got '%s'", a);
            memcpy(lo_s, a, n);
            lo_s[n] = 0;
            double lo, hi;
            if (cli_parse_double(lo_s, -1e30, 1e30, &lo) ||
                cli_parse_double(comma + 1, -1e30, 1e30, &hi) || !(lo < hi))
                return fail(argv0, "--attr-range: expected LO,HI with LO < HI, got '%s'", a);
            cfg->attr_lo = (float)lo;
            cfg->attr_hi = (float)hi;
            cfg->attr_range_set = 1;
            break;
        }
        case O_VDB: {
            size_t n = strlen(a);
            if (n < 5 || strcmp(a + n - 4, ".vdb") != 0)
                return fail(argv0, "--vdb-out: expected a FILE.vdb, got '%s'", a);
            if (nf_name_pattern(a) < 0)
                return fail(argv0, "--vdb-out: '%s': at most one %%d-style number, no other %%",
                            a);
            cfg->vdb_out = a;
            break;
        }
        case O_VDB_VOXEL:
            if (cli_parse_double(a, 1e-9, 1e9, &d))
                return fail(argv0, "--vdb-voxel: expected a length > 0, got '%s'", a);
            cfg->vdb_voxel = d;
            break;
        case O_COLOR_BY:
            if (!a[0] || strlen(a) >= FRAME_NAME_MAX + 4)
                return fail(argv0, "--color-by: expected an array name (speed, pressure...), got '%s'",
                            a);
            cfg->colour_by = a;
            break;
        case O_LEGEND:
            cfg->legend = 1;
            break;
        case O_NO_SCENE:
            cfg->no_scene = 1;
            break;
        case O_EYE:
        case O_AT:
        case O_UP: {
            double *v = c == O_EYE ? cfg->eye : c == O_AT ? cfg->at : cfg->up;
            if (rc_parse_vec3(a, v))
                return fail(argv0, "--%s: expected X,Y,Z, got '%s'",
                            c == O_EYE  ? "eye"
                            : c == O_AT ? "at"
                                        : "up",
                            a);
            *(c == O_EYE ? &cfg->eye_set : c == O_AT ? &cfg->at_set : &cfg->up_set) = 1;
            break;
        }
        case O_FOV:
            if (cli_parse_double(a, 1.0, 170.0, &d))
                return fail(argv0, "--fov: expected degrees in 1..170, got '%s'", a);
            cfg->fov = d;
            cfg->fov_set = 1;
            break;
        case O_SIZE:
            if (cli_parse_size(a, 1, 16384, &cfg->width, &cfg->height))
                return fail(argv0, "--size: expected WxH (1..16384 each), got '%s'", a);
            break;
        case O_BACKEND:
            if (glctx_parse_backend(a, &cfg->backend))
                return fail(argv0, "--backend: expected auto, glfw, egl or osmesa, got '%s'", a);
            break;
        case O_DEBUG:
            cfg->debug = 1;
            break;
        case O_FRAMES:
            if (cli_parse_long(a, 0, LONG_MAX, &l))
                return fail(argv0, "--frames: expected a count >= 0, got '%s'", a);
            cfg->frames = l;
            break;
        case O_OUT:
            cfg->out_dir = a;
            break;
        case O_WRITE:
            if (parse_write(a, &cfg->write))
                return fail(argv0, "--write: expected a list of depth,normal,mask, got '%s'", a);
            break;
        case O_STATS:
            cfg->stats_path = a;
            break;
        case O_TIMEOUT:
            if (cli_parse_double(a, 0.001, 1e7, &d))
                return fail(argv0, "--timeout: expected seconds > 0, got '%s'", a);
            cfg->timeout_s = d;
            cfg->timeout_set = 1;
            break;
        case O_MESH: {
            size_t n = strlen(a);
            if (n < 5 || (strcmp(a + n - 4, ".ply") && strcmp(a + n - 4, ".obj")))
                return fail(argv0, "--mesh-out: expected a FILE.ply or FILE.obj, got '%s'", a);
            if (nf_name_pattern(a) < 0)
                return fail(argv0, "--mesh-out: '%s': at most one %%d-style number, no other %%",
                            a);
            cfg->mesh_out = a;
            break;
        }
        case O_FRAME:
            if (cli_parse_long(a, 0, LONG_MAX, &l))
                return fail(argv0, "--frame: expected a frame number >= 0, got '%s'", a);
            cfg->node_frame = l;
            break;
        case O_MAXMEM:
            if (cli_parse_double(a, 0.01, 1e6, &d))
                return fail(argv0, "--max-memory: expected GiB in 0.01..1e6, got '%s'", a);
            cfg->max_mem_gib = d;
            break;
        case O_NUMBER:
            if (strcmp(a, "count") && strcmp(a, "source"))
                return fail(argv0, "--number: expected count or source, got '%s'", a);
            cfg->number_source = strcmp(a, "source") == 0;
            break;
        case O_VIDEO:
            if (!*a)
                return fail(argv0, "--video: expected a file name");
            cfg->video = a;
            break;
        case O_VIDEO_FPS:
            if (cli_parse_double(a, 1.0, 240.0, &d))
                return fail(argv0, "--video-fps: expected frames per second in 1..240, got '%s'", a);
            cfg->video_fps = d;
            break;
        case O_TIME_SCALE:
            if (cli_parse_double(a, 1e-3, 1e6, &d))
                return fail(argv0, "--time-scale: expected a factor > 0 (5: a simulated second "
                                   "lasts 5 s), got '%s'",
                            a);
            cfg->time_scale = d;
            break;
        case O_FPS:
            if (cli_parse_double(a, 0.01, 1000.0, &d))
                return fail(argv0, "--fps: expected frames per second in 0.01..1000, got '%s'", a);
            cfg->fps = d;
            break;
        case O_MCRES:
            if (cli_parse_long(a, 4, 1024, &l))
                return fail(argv0, "--mc-res: expected 4..1024, got '%s'", a);
            cfg->mc_res = (int)l;
            break;
        case O_BREAKDOWN:
            cfg->breakdown = 1;
            break;
        case O_QUIET:
            cfg->quiet = 1;
            break;
        case O_HELP:
            view_usage(stdout, argv0);
            return 1;
        case ':':
            return fail(argv0, "option %s needs an argument (see --help)", argv[optind - 1]);
        default:
            return fail(argv0, "unknown option '%s' (see --help)", argv[optind - 1]);
        }
    }
    if (optind < argc)
        return fail(argv0, "unexpected argument '%s' (see --help)", argv[optind]);
    if (cfg->colour_by && !shading_set)
        cfg->rc.shading = RC_SHADE_ATTR;
    return view_args_check(cfg, argv0, inputs, cull_set);
}
