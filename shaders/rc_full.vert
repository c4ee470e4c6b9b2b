// rc_full.vert: one triangle covering the viewport (the brute-force baseline).
flat out uint v_node;
void main()
{
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    v_node = 0u;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
