// screen.vert.glsl: one triangle that covers the screen (gl_VertexID 0..2),
// for the background and the resolve passes.
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
