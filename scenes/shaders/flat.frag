#version 300 es
precision mediump float;
flat in vec3 face_color;
in float shade;
out vec4 o;
void main() {
    o = vec4(face_color * shade, 1.0);
}
