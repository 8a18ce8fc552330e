precision mediump float;

uniform vec3 Ia, Is, Id;
uniform vec3 Ka, Ks, Kd;
uniform float s;
uniform mat4 uEyeToWorld;

varying vec3 vertNormalEye;
varying vec4 vertPositionEye;
varying vec4 lightSourcePositionEye;

void main(void) {
    vec3 L = normalize(lightSourcePositionEye.xyz - vertPositionEye.xyz);
    vec3 N = normalize(vertNormalEye);
    float dotNL = max(dot(N, L), 0.0);

    vec3 V = normalize(-vertPositionEye.xyz);
    vec3 R = reflect(-L, N);
    float dotRVs = pow(max(dot(R, V), 0.0), s);

    vec3 shadedColor = Ka * Ia + Kd * Id * dotNL + Ks * Is * dotRVs;
    shadedColor = Ka * Ia + (shadedColor - Ka * Ia) * glint_visibility((uEyeToWorld * vertPositionEye).xyz, (uEyeToWorld * lightSourcePositionEye).xyz);
    gl_FragColor = vec4(shadedColor, 1.0);
}
