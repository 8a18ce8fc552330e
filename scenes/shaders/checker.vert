#version 330
layout(location = 0) in vec3 pos;
uniform mat4 mvp;
out vec2 v_xz;
void main() {
    v_xz = pos.xz;
    gl_Position = mvp * vec4(pos, 1.0);
}
