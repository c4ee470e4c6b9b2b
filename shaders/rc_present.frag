// rc_present.frag: copies the colour target (used when a blit cannot scale).
layout(binding = 0) uniform sampler2D u_colour;
uniform vec2 u_scale;
out vec4 o_colour;
void main()
{
    o_colour = texture(u_colour, gl_FragCoord.xy * u_scale);
}
