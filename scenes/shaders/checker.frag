#version 330
in vec2 v_xz;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;
void main() {
    // a procedural checker on the plane's model-space x, z: no texture
    float k = mod(floor(v_xz.x * freq) + floor(v_xz.y * freq), 2.0);
    color = vec4(mix(colors[0], colors[1], k), 1.0);
}
