// resolve.frag.glsl: supersampling's last step: the mean of the pixel's
// k x k samples (linear RGB, each clamped; alpha the mean of their kinds),
// encoded as sRGB (reference.c averages the same way).
uniform sampler2D uSamples;
uniform int uK;

out vec4 fragColor;

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy) * uK;
  vec4 sum = vec4(0.0);
  for (int j = 0; j < uK; j++)
    for (int i = 0; i < uK; i++) sum += texelFetch(uSamples, p + ivec2(i, j), 0);
  sum /= float(uK * uK);
  fragColor = vec4(srgbEncode(sum.r), srgbEncode(sum.g), srgbEncode(sum.b), sum.a);
}
