// background.frag.glsl: the environment where the camera ray hits nothing,
// drawn before the instances: the ray through the pixel centre exactly as
// scene_camera_ray makes it (formats/scene.md, "Rendering").
uniform vec3 uCamRight, uCamUp, uCamForward;
uniform vec2 uCamTan;  // tan(fov / 2) W / H, tan(fov / 2)
uniform vec2 uCamSize; // the target's width and height in pixels

out vec4 fragColor;

void main() {
  // GL's row 0 is the bottom one: 1 - 2 (y + 0.5) / H with y counted from
  // the top is 2 gl_FragCoord.y / H - 1.
  float a = (2.0 * gl_FragCoord.x / uCamSize.x - 1.0) * uCamTan.x;
  float b = (2.0 * gl_FragCoord.y / uCamSize.y - 1.0) * uCamTan.y;
  vec3 c = envColor(normalize(uCamForward + a * uCamRight + b * uCamUp));
  fragColor = vec4(srgbEncode(c.r), srgbEncode(c.g), srgbEncode(c.b), 0.0);
}
