#version 330 core
in vec3 position;
in vec3 normal;
uniform mat4 model;
uniform mat4 view_projection;
uniform mat3 world_normal_matrix;
out vec3 P;
out vec3 N;
void main() {
    P = (model * vec4(position, 1.0)).xyz;
    N = normalize(world_normal_matrix * normal);
    gl_Position = view_projection * vec4(P, 1.0);
}
