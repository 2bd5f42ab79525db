// depth.frag.glsl: the depth pre-pass, so that the tracing fragment shader
// runs once per pixel rather than once per covering fragment.
out vec4 fragColor;
void main() { fragColor = vec4(0.0); }
