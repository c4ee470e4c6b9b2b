/* gl.h: the only GL include of render/. GL entry points come from libepoxy, which serves
 * GLFW and EGL contexts.
 *
 * The OSMesa build (BLOBCAST_GL_OSMESA defined, see render/gl/CMakeLists.txt and glctx_osmesa.c)
 * cannot use libepoxy: epoxy aborts when the current context is neither GLX nor EGL. It
 * compiles the same GL code against the Khronos core header, and every gl* name is a macro
 * for a function pointer that glctx_osmesa.c loads with OSMesaGetProcAddress (libOSMesa
 * exports only part of the 4.5 core entry points; ~750 of the header's, the 4.5 DSA calls
 * among them, are missing). The pointers and macros are generated at configure time from
 * <GL/glcorearb.h> (render/gl/gl_osmesa_gen.cmake). No epoxy_* helpers there: test extensions
 * with glGetStringi(GL_EXTENSIONS, i). A file that also includes <GL/osmesa.h> (hence
 * <GL/gl.h>) must include it before this header.
 */
#ifndef BLOBCAST_GL_H
#define BLOBCAST_GL_H

#ifdef BLOBCAST_GL_OSMESA
#include <GL/glcorearb.h>
#include "bc_gl_osmesa_procs.h" /* generated: every gl* is a pointer loaded at context creation */
#else
#include <epoxy/gl.h>
#endif

#endif
