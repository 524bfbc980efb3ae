// Texel selection probe pass (tests/e2e/texelSelect.test.js): one probe per pixel into a float
// target. PROBE_MODE 0: select_texel, (atlas x, atlas y, level, 0); 1: bilinear_texels, corner
// probeCorner's (atlas x, atlas y, level, weight); 2: spmm_random of the probe's pixel (its own
// gl_FragCoord where the input's x is negative) and sample index.
#include "random.glsl"
#include "texel_select.glsl"

layout(location = 0) out highp vec4 pc_fragColor;

// 3 texels a probe, PROBE_COLUMNS probes a row. Modes 0 and 1: (uv, dx), (dy, 0, 0), xi.
// Mode 2: (pixel x, pixel y, sample index mod 2^16, sample index / 2^16), unused, unused.
uniform highp sampler2D probeInputs;
uniform int probeCorner;

void main() {
	ivec2 at = ivec2(3 * int(gl_FragCoord.x), int(gl_FragCoord.y));
	vec4 a = texelFetch(probeInputs, at, 0);
#if PROBE_MODE == 0
	vec4 b = texelFetch(probeInputs, at + ivec2(1, 0), 0);
	vec4 xi = texelFetch(probeInputs, at + ivec2(2, 0), 0);
	pc_fragColor = vec4(vec3(select_texel(a.xy, a.zw, b.xy, xi)), 0.0);
#elif PROBE_MODE == 1
	BilinearTexels t = bilinear_texels(a.xy);
	pc_fragColor = vec4(vec3(t.texel[probeCorner]), t.weight[probeCorner]);
#else
	uvec2 pixel = a.x < 0.0 ? uvec2(gl_FragCoord.xy) : uvec2(a.xy);
	pc_fragColor = spmm_random(pixel, uint(a.z) + 65536u * uint(a.w));
#endif
}
