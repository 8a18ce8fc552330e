#version 300 es
in vec3 position;
in vec3 normal;
uniform mat4 mvp;
uniform mat4 model;
uniform mat3 nworld;
out vec3 n_world;
out vec3 p_world;
void main() {
    n_world = nworld * normal;
    p_world = (model * vec4(position, 1.0)).xyz;
    gl_Position = mvp * vec4(position, 1.0);
}
