#version 300 es
in vec3 p;
in vec3 n;
uniform mat4 mvp;
uniform mat3 nm;
flat out vec3 face_color;
out float shade;
void main() {
    // flat: each triangle takes its last (provoking) vertex's colour
    face_color = 0.5 + 0.5 * normalize(p);
    shade = 0.6 + 0.4 * normalize(nm * n).z;
    gl_Position = mvp * vec4(p, 1.0);
}
