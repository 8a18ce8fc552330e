#version 300 es
precision highp float;
in vec3 n_world;
in vec3 p_world;
uniform vec3 eye;
uniform vec3 base;
uniform vec3 rim_color;
uniform float rim_power;
out vec4 frag;
void main() {
    vec3 N = normalize(n_world);
    vec3 V = normalize(eye - p_world);
    float nv = max(dot(N, V), 0.0);
    frag = vec4(base * nv + rim_color * pow(1.0 - nv, rim_power), 1.0);
}
