#version 330
in vec3 vN;
uniform vec3 uColor;
out vec4 color;
void main() {
    vec3 c = clamp(uColor * abs(vN.z), 0.0, 1.0);
    color = vec4(mix(c, vec3(1.0), step(0.9, length(c))), 1.0);
}
