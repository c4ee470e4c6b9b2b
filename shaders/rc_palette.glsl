// rc_palette.glsl: the compositing's light and colours, in one place for the two shaders that
// use them: rc_compose.frag draws with them, and rc_exit_tau.glsl (in rc_pixel.comp) bounds
// the coarse exit's tolerance by them (docs/water.md, "The colour's contrast").
const vec3 PAL_LIGHT = vec3(0.3464, 0.7918, 0.4949); // normalize(0.35, 0.8, 0.5)
const vec3 PAL_SKY_HORIZON = vec3(0.82, 0.86, 0.90);
const vec3 PAL_SKY_ZENITH = vec3(0.32, 0.52, 0.82);
const vec3 PAL_SKY_BELOW = vec3(0.36, 0.36, 0.38);
const vec3 PAL_FLOOR = vec3(0.58, 0.57, 0.54);
const vec3 PAL_FLOOR_LINE = vec3(0.30, 0.30, 0.32);
const float PAL_FLOOR_LINE_MIX = 0.8; // the grid lines' weight at their centre
const vec3 PAL_GLASS = vec3(0.85, 0.92, 1.0); // the tank's walls' tint
const float PAL_FAR_GLASS_MIX = 0.10;
const vec3 PAL_FAR_EDGE = vec3(0.20, 0.22, 0.26); // the far wall's edge lines
const float PAL_FAR_EDGE_MIX = 0.6;
const vec3 PAL_WATER_BODY = vec3(0.02, 0.10, 0.16); // lit by 0.4 .. 1
