// rc_rect.vert: rectangles given in window pixels (x right, y up), two triangles each: the
// compositing pass's runs of screen tiles, or one rectangle over the viewport
// (render/raycast/rc_compose.c). Their corners lie on pixel edges, so every pixel centre is
// inside exactly one rectangle.
layout(location = 0) in vec2 a_px;
uniform vec2 u_ndc_scale; // 2 / the viewport's size
void main()
{
    gl_Position = vec4(a_px * u_ndc_scale - 1.0, 0.0, 1.0);
}
