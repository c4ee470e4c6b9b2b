// rc_slab.glsl: the ray-box slab test's per-axis stretches, shared by the cast's clip box
// (rc_ray.glsl), the brute-force pass's scene bounds (rc_cast.frag) and the compositing's
// boxes (rc_compose.frag).
//
// The ray o + t d lies in the slab lo[k] <= x[k] <= hi[k] for t in [tn[k], tf[k]]. A ray
// parallel to the slab (d[k] == 0, either sign) never crosses it: it lies in it for every t
// when lo[k] <= o[k] <= hi[k] (the closed slab: an origin on its boundary is in it) and for
// none otherwise. Computed as (lo - o) / d, an origin exactly on the boundary would give
// 0 x inf = NaN there; the CPU reference uses the same rule (core_nodeset_clip_range).
void slab_ranges(vec3 o, vec3 d, vec3 lo, vec3 hi, out vec3 tn, out vec3 tf)
{
    vec3 inv = 1.0 / d;
    vec3 ta = (lo - o) * inv, tb = (hi - o) * inv;
    tn = min(ta, tb);
    tf = max(ta, tb);
    float inf = uintBitsToFloat(0x7F800000u);
    for (int k = 0; k < 3; k++)
        if (d[k] == 0.0) {
            bool in_slab = o[k] >= lo[k] && o[k] <= hi[k];
            tn[k] = in_slab ? -inf : inf;
            tf[k] = in_slab ? inf : -inf;
        }
}
