attribute vec3 aVertexPosition;
attribute vec3 aVertexNormal;

uniform mat4 uMVMatrix;
uniform mat4 uPMatrix;
uniform mat3 uNMatrix;

uniform vec3 L;
uniform vec3 Ia;
uniform vec3 Ip;

uniform vec3 Ka;
uniform vec3 Kd;

varying vec3 shadedColor;

void main(void) {
    gl_Position = uPMatrix * uMVMatrix * vec4(aVertexPosition, 1.0);

    vec3 N = uNMatrix * normalize(aVertexNormal);
    float dotNL = max(dot(N, L), 0.0);
    shadedColor = Ka * Ia + Kd * Ip * dotNL;
}
