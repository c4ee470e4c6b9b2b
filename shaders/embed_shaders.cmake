# shaders/embed_shaders.cmake: run as `cmake -DOUT=file.c -DSRC_DIR=dir -DFILES=a,b -P`.
# Writes a C file holding every shader as a NUL-terminated byte array plus a lookup table,
# so that binaries never read shaders from the working directory. It defines
# rc_shader_source, declared in render/raycast/rc_shader.h; which program is built from
# which of these files is the table in render/raycast/rc_shader.c.
set(body "/* Generated from shaders/ by shaders/embed_shaders.cmake: do not edit. */\n")
string(APPEND body "#include \"rc_shader.h\"\n\n#include <stddef.h>\n#include <string.h>\n\n")
set(table "")
string(REPLACE "," ";" FILES "${FILES}")
set(i 0)
foreach(f ${FILES})
  file(READ "${SRC_DIR}/${f}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," hex "${hex}")
  string(REGEX REPLACE "(0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],0x[0-9a-f][0-9a-f],)" "\\1\n" hex "${hex}")
  string(APPEND body "static const char shader_${i}[] = {\n${hex}0x00};\n")
  string(APPEND table "    {\"${f}\", shader_${i}},\n")
  math(EXPR i "${i} + 1")
endforeach()
string(APPEND body "\nstatic const struct {\n    const char *name;\n    const char *src;\n} table[] = {\n${table}};\n\n")
string(APPEND body "const char *rc_shader_source(const char *name)\n{\n")
string(APPEND body "    for (size_t k = 0; k < sizeof table / sizeof table[0]; k++)\n")
string(APPEND body "        if (strcmp(table[k].name, name) == 0)\n            return table[k].src;\n")
string(APPEND body "    return NULL;\n}\n")
file(WRITE "${OUT}.tmp" "${body}")
file(RENAME "${OUT}.tmp" "${OUT}")
