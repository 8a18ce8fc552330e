#version 330 core
#define MAX_LIGHTS 4
in vec3 P;
in vec3 N;
uniform int count;
uniform vec3 positions[MAX_LIGHTS];
uniform vec3 diffuse[MAX_LIGHTS];
uniform int types[MAX_LIGHTS];
uniform vec3 kd;
uniform vec3 ia;
out vec4 color;
void main() {
    vec3 n = normalize(N);
    vec3 sum = kd * ia;
    for (int i = 0; i < count; ++i) {
        if (types[i] != 1) continue;           // point lights only
        vec3 L = normalize(positions[i] - P);
        sum += kd * diffuse[i] * max(dot(n, L), 0.0);
    }
    color = vec4(sum, 1.0);
}
