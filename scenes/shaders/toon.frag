precision mediump float;
uniform vec3 uLightDir;
uniform vec3 uColor;
uniform float uBands;
varying vec3 vNormal;
void main() {
    float nl = max(dot(normalize(vNormal), uLightDir), 0.0);
    // 4 bands; the band edges fall where nl * uBands is a whole number
    float band = floor(nl * uBands) / uBands;
    gl_FragColor = vec4(uColor * (0.25 + 0.75 * band), 1.0);
}
