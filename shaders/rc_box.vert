// rc_box.vert: one axis-aligned box per node, instanced. The instance picks the node from
// the front-to-back sorted box list; the box is the cube of the node's ball (iso-ball for
// the bounded field, support ball for the classic one). Triangles wind counter-clockwise
// seen from outside, so culling front faces keeps the back faces: every ray that meets the
// box in front of the eye leaves it through a back face, camera inside the box included.
#include "field.glsl"
layout(std430, binding = 0) readonly buffer rc_nodes_buf { rc_node_gpu nodes[]; };
layout(std430, binding = 3) readonly buffer rc_boxes_buf { uint boxes[]; };

uniform mat4 u_viewproj;
flat out uint v_node;

const int cube_corner[36] = int[36](0, 4, 6, 0, 6, 2,  // -x
                                    5, 1, 3, 5, 3, 7,  // +x
                                    0, 1, 5, 0, 5, 4,  // -y
                                    3, 2, 6, 3, 6, 7,  // +y
                                    1, 0, 2, 1, 2, 3,  // -z
                                    4, 5, 7, 4, 7, 6); // +z

void main()
{
    uint n = boxes[gl_InstanceID];
    v_node = n;
    int c = cube_corner[gl_VertexID];
    vec3 corner = vec3(float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1)) * 2.0 - 1.0;
    vec3 p = nodes[n].pr.xyz + corner * nodes[n].sa.z;
    gl_Position = u_viewproj * vec4(p, 1.0);
}
