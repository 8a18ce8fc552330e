precision mediump float;
varying vec2 vXZ;
uniform bool uInvert;
void main() {
    // round holes on a grid: what is behind shows through
    vec2 c = fract(vXZ * 1.25) - 0.5;
    bool hole = dot(c, c) < 0.09;
    if (hole != uInvert) {
        discard;
    }
    gl_FragColor = vec4(0.5 + 0.1 * vXZ, 0.6, 1.0);
}
