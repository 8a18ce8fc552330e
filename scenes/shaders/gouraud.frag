precision mediump float;

varying vec3 shadedColor;

void main(void) {
    gl_FragColor = vec4(shadedColor, 1.0);
}
