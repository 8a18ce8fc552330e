#version 450
in vec2 v_xz;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;

void main() {
    // lines along u = k and v = k, one pixel wide wherever they are:
    // the distance to the nearest line over the pattern's change per
    // pixel (the length of its screen gradient, dFdx and dFdyFine)
    vec2 uv = v_xz * freq;
    vec2 d = abs(fract(uv - 0.5) - 0.5);
    vec2 dx = dFdx(uv);
    vec2 dy = dFdyFine(uv);
    vec2 px = d / max(sqrt(dx * dx + dy * dy), vec2(1e-6));
    float line = 1.0 - clamp(min(px.x, px.y) - 0.5, 0.0, 1.0);
    color = vec4(mix(colors[0], colors[1], line), 1.0);
}
