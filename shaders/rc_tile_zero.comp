// rc_tile_zero.comp: zeros in the t and normal targets over the screen tiles of a list, the
// tiles the fluid has left since the last tile frame (render/raycast/rc_tile_clear.c): with
// them, a tile frame leaves the same bytes as a full-screen clear before the walk would,
// without one. One workgroup per listed tile; tiles count rows from the top and the
// targets' rows from the bottom, as in rc_pixel.comp's tile_pixel.
layout(local_size_x = 64) in;

layout(std430, binding = 12) readonly buffer rc_zero_list_buf { uint zero_tile[]; };
layout(r32f, binding = 3) uniform writeonly image2D u_out_t;
layout(rgba32f, binding = 4) uniform writeonly image2D u_out_normal;
uniform int u_tile_size; // 8 or 16 pixels
uniform ivec2 u_size;    // the targets' width and height

void main()
{
    uint tile = zero_tile[gl_WorkGroupID.x];
    int s = u_tile_size, nx = (u_size.x + s - 1) / s;
    int x0 = int(tile % uint(nx)) * s, y0 = int(tile / uint(nx)) * s;
    for (int i = int(gl_LocalInvocationIndex); i < s * s; i += 64) {
        int col = x0 + i % s, row = y0 + i / s;
        if (col < u_size.x && row < u_size.y) {
            ivec2 px = ivec2(col, u_size.y - 1 - row);
            imageStore(u_out_t, px, vec4(0.0));
            imageStore(u_out_normal, px, vec4(0.0));
        }
    }
}
