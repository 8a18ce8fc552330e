attribute vec3 aVertexPosition;
attribute vec3 aVertexNormal;

uniform mat4 uMVMMatrix;
uniform mat4 uPMMatrix;
uniform mat3 uNMatrix;

uniform vec3 uLightSourcePosition;

varying vec3 vertNormalEye;
varying vec4 vertPositionEye;
varying vec4 lightSourcePositionEye;

void main(void) {
    vertPositionEye = uMVMMatrix * vec4(aVertexPosition, 1.0);
    gl_Position = uPMMatrix * vertPositionEye;
    vertNormalEye = uNMatrix * normalize(aVertexNormal);
    lightSourcePositionEye = uMVMMatrix * vec4(uLightSourcePosition, 1.0);
}
