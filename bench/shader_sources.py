#!/usr/bin/env python3
"""shader_sources.py REV: each ray-caster program's source as render/raycast/rc_shader.c
assembles it (its includes expanded, one level deep), from git revision REV against the
working tree's shaders/, without the #line directives that frame each included file (their
source numbers shift when a file is added). Prints per program whether the two are
byte-identical, and whether they are once whole-line // comments are left out: a pure move
of code between shader files changes neither the code nor its order. Standard library only;
run in the repository root."""
import re
import subprocess
import sys

def get(rev, name):
    if rev == 'WT':
        return open('shaders/' + name).read()
    return subprocess.run(['git', 'show', '%s:shaders/%s' % (rev, name)], capture_output=True, text=True, check=True).stdout
def expand(rev, name, depth=0):
    out = []
    for l in get(rev, name).split('\n'):
        m = re.match(r'#include "([^"]+)"', l)
        if m:
            out += expand(rev, m.group(1), depth + 1)
        else:
            out.append(l)
    return out
def strip(lines, comments):
    r = []
    for l in lines:
        if comments and l.strip().startswith('//'):
            continue
        r.append(l)
    return '\n'.join(r)
progs = ['rc_box.vert', 'rc_quad.vert', 'rc_full.vert', 'rc_rect.vert', 'rc_cast.frag', 'rc_cand.frag', 'rc_pixel.comp', 'rc_field_check.comp', 'rc_compose.frag']
for p in progs:
    a, b = expand(sys.argv[1], p), expand('WT', p)
    print('%-20s sources %s; byte-identical: %s; without whole-line comments: %s' % (
        p, 'same' if a == b else 'differ', strip(a, 0) == strip(b, 0), strip(a, 1) == strip(b, 1)))
