// Parallax and horizon probe pass (tests/e2e/parallax.test.js): one probe per pixel into a float
// target. PROBE_MODE 0: (parallax_uv, height_at(uv0), 0) over the R16F height texture
// heightMap; 1: (horizon_visibility, 0, 0, 0).
#include "parallax.glsl"
#include "horizon_visibility.glsl"

layout(location = 0) out highp vec4 pc_fragColor;

// 3 texels a probe, PROBE_COLUMNS probes a row. Mode 0: (uv0, heightMax, steps),
// (wo, refinements), unused. Mode 1: angles of sectors 0-3, 4-7, (wi, softness).
uniform highp sampler2D probeInputs;
uniform highp sampler2D heightMap;

void main() {
	ivec2 at = ivec2(3 * int(gl_FragCoord.x), int(gl_FragCoord.y));
	vec4 a = texelFetch(probeInputs, at, 0);
	vec4 b = texelFetch(probeInputs, at + ivec2(1, 0), 0);
#if PROBE_MODE == 0
	vec2 uv = parallax_uv(heightMap, a.xy, b.xyz, a.z, int(a.w), int(b.w));
	pc_fragColor = vec4(uv, height_at(heightMap, a.xy), 0.0);
#else
	vec4 c = texelFetch(probeInputs, at + ivec2(2, 0), 0);
	pc_fragColor = vec4(horizon_visibility(a, b, c.xyz, c.w), 0.0, 0.0, 0.0);
#endif
}
