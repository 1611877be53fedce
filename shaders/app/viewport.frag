#version 430 core
// The viewport's display transform: linear scene values → exposure (stops) → gamma → sRGB
// encode for the monitor. Values outside 0…1 after it clip, as on any SDR monitor.
//   out = srgb( max(v · 2^u_exposure, 0) ^ (1 / u_gamma) )
// The image is sampled with nearest filtering, so at 1:1 each screen pixel is one image pixel.
uniform sampler2D u_image;
uniform float u_exposure;  // stops
uniform float u_gamma;     // display gamma adjustment (1: none)
uniform int u_channels;    // 1: grey, shown in all three channels

in vec2 v_uv;
out vec4 o_color;

float linearToSrgb(float l) {
    return l <= 0.0031308 ? 12.92 * l : 1.055 * pow(l, 1.0 / 2.4) - 0.055;
}

void main() {
    vec4 v = texture(u_image, v_uv);
    vec3 c = u_channels == 1 ? v.rrr : v.rgb;
    c = max(c * exp2(u_exposure), vec3(0.0));
    c = pow(c, vec3(1.0 / u_gamma));
    o_color = vec4(linearToSrgb(c.r), linearToSrgb(c.g), linearToSrgb(c.b), 1.0);
}
