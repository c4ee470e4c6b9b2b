/* gl.h: the only GL include of render/. GL entry points come from libepoxy, which serves
 * GLFW and EGL contexts (see glctx.h for how the OSMesa backend gets its own). */
#ifndef BLOBCAST_GL_H
#define BLOBCAST_GL_H

#include <epoxy/gl.h>

#endif
