/* view_main.c: main() of blobcast-view (and of blobcast-view-osmesa, the same sources
 * built against libOSMesa). Parses the command line, hands --backend osmesa to the OSMesa
 * executable beside this one, and runs the viewer. See view.h for the pieces. */
#include "view.h"

#include "cli.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef BLOBCAST_GL_OSMESA
/* LeakSanitizer hook (an unused function without sanitizers): libOSMesa keeps a few hundred bytes
 * of context state past OSMesaDestroyContext (Mesa's, not ours; the EGL build has no suppression).
 */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\n";
}
#endif

#ifndef BLOBCAST_GL_OSMESA
/* The OSMesa build lives in its own executable (libepoxy aborts on OSMesa contexts):
 * replace this process with it, same arguments. Returns (CLI_EXIT_RUNTIME) only on failure. */
static int exec_osmesa(char **argv)
{
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 32);
    if (n <= 0) {
        fprintf(stderr, "blobcast-view: cannot find my own executable: %s\n", strerror(errno));
        return CLI_EXIT_RUNTIME;
    }
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    strcpy(slash ? slash + 1 : self, "blobcast-view-osmesa");
    if (access(self, X_OK) != 0) {
        fprintf(stderr, "blobcast-view: --backend osmesa: %s is not built (needs libOSMesa)\n",
                self);
        return CLI_EXIT_RUNTIME;
    }
    argv[0] = self;
    execv(self, argv);
    fprintf(stderr, "blobcast-view: cannot run %s: %s\n", self, strerror(errno));
    return CLI_EXIT_RUNTIME;
}
#endif

int main(int argc, char **argv)
{
    view_config cfg;
    int rc = view_args_parse(&cfg, argc, argv);
    if (rc > 0)
        return CLI_EXIT_OK; /* --help, --version */
    if (rc < 0)
        return CLI_EXIT_USAGE;
#ifndef BLOBCAST_GL_OSMESA
    if (cfg.backend == GLCTX_OSMESA)
        return exec_osmesa(argv);
#endif
    view_install_signals();
    /* Every failure past the command line is a run-time error: 1, whatever the piece said. */
    int st = cfg.vdb_out ? view_vdb_run(&cfg) : cfg.mesh_out ? view_mesh_run(&cfg) : view_run(&cfg);
    return st == 0 ? CLI_EXIT_OK : CLI_EXIT_RUNTIME;
}
