attribute vec3 aPos;
uniform mat4 uMVP;
varying vec2 vXZ;
void main() {
    vXZ = aPos.xz;
    gl_Position = uMVP * vec4(aPos, 1.0);
}
