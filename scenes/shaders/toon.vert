// GLSL ES 1.00 (WebGL 1): toon bands, world-space lighting
attribute vec3 aPos;
attribute vec3 aNormal;
uniform mat4 uModel;
uniform mat4 uViewProj;
uniform mat3 uWorldNormal;
varying vec3 vNormal;
void main() {
    vNormal = uWorldNormal * aNormal;
    gl_Position = uViewProj * uModel * vec4(aPos, 1.0);
}
