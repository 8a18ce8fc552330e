precision mediump float;
uniform vec3 uColor;
uniform vec3 uLight;
uniform int uCount;
uniform float uBands;
varying vec3 vN;
varying vec2 vUV;
float band(float x) { return floor(x * uBands) / uBands; }
void main() {
    vec3 n = normalize(vN);
    float nl = max(dot(n, normalize(uLight)), 0.0);
    float acc = 0.0;
    for (int i = 0; i < 4; i++) {
        if (i >= uCount) break;
        acc += band(nl) * 0.5;
    }
    if (mod(floor(vUV.x * 4.0) + floor(vUV.y * 4.0), 2.0) > 0.5 && acc < 0.1) discard;
    float a[3];
    a[0] = 0.2; a[1] = 0.5; a[2] = acc;
    gl_FragColor = vec4(uColor * (a[0] + a[2]) + vec3(pow(nl, 8.0)), 1.0);
}
