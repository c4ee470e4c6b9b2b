// rc_cand.frag: the first pass of the per-pixel lists (render/raycast/raycast.c, essay).
// Every box fragment whose ray meets its node's ball appends (node, next) and the segment's
// entry t0 to its pixel's list: a linked list through rc_cand_buf headed by u_head. The
// first candidate of a pixel also appends the pixel to rc_pix_buf, the compute pass's work
// list. Entries past u_cand_cap are counted but not stored; raycast.c then grows the
// storage and redoes the pass, so no candidate is ever lost. No colour, no depth: this
// shader is small so that the ~40 fragments per covered pixel cost little.
#include "field.glsl"
#include "rc_slab.glsl"
#include "rc_ray.glsl"

layout(early_fragment_tests) in;
layout(std430, binding = 4) buffer rc_count_buf { uint counters[]; }; // [2] entries, [3] pixels
layout(std430, binding = 5) writeonly buffer rc_cand_buf { uvec2 cand[]; };
layout(std430, binding = 6) writeonly buffer rc_cand_t_buf { float cand_t[]; };
layout(std430, binding = 7) writeonly buffer rc_pix_buf { uint pix_list[]; };
layout(r32ui, binding = 1) uniform coherent uimage2D u_head;
uniform uint u_cand_cap;

flat in uint v_node;

void main()
{
    vec3 d = pixel_ray(gl_FragCoord.xy);
    float t0, t1;
    if (!ball_segment(v_node, d, t0, t1))
        discard;
    uint i = atomicAdd(counters[2], 1u);
    if (i >= u_cand_cap)
        return;
    ivec2 px = ivec2(gl_FragCoord.xy);
    uint prev = imageAtomicExchange(u_head, px, i);
    cand[i] = uvec2(v_node, prev);
    cand_t[i] = t0;
    if (prev == 0xFFFFFFFFu)
        pix_list[atomicAdd(counters[3], 1u)] = uint(px.x) | uint(px.y) << 16;
}
