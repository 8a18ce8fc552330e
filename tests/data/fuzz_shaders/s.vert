attribute vec3 aPos;
attribute vec3 aNormal;
uniform mat4 uMVP;
uniform mat3 uNM;
varying vec3 vN;
varying vec2 vUV;
void main() {
    vN = uNM * aNormal;
    vUV = aPos.xy * 0.5 + 0.5;
    gl_Position = uMVP * vec4(aPos, 1.0);
}
