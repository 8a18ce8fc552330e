#version 330
in vec2 v_xz;
uniform float freq;
uniform vec3 colors[2];
out vec4 color;

// +1 on one half of each unit period of u, -1 on the other, blended
// linearly over one pixel across each edge: `w` is how much u changes
// from one pixel to the next (fwidth), so the edge is as wide on screen
// near the camera as far from it.
float stripe(float u, float w) {
    // a triangle wave of slope ±1: zero on the edges (u = k/2), ±1/4 between
    float t = 0.25 - abs(fract(u + 0.25) - 0.5);
    return clamp(2.0 * t / max(w, 1e-6), -1.0, 1.0);
}

void main() {
    // the checker of checker.frag, antialiased with fwidth: far squares,
    // smaller than a pixel, fade to the mean colour instead of aliasing
    // (half a period of `stripe` per square of checker.frag)
    vec2 uv = v_xz * (0.5 * freq);
    vec2 w = fwidth(uv);
    float k = 0.5 - 0.5 * stripe(uv.x, w.x) * stripe(uv.y, w.y);
    color = vec4(mix(colors[0], colors[1], k), 1.0);
}
