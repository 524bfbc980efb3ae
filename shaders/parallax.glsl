// The parallax march of issue 14: the surface point a pixel shows, where the view ray through
// its reference-plane uv first meets the height field (view-dependent displacement, Wang et al.
// 2003; steep parallax with a binary refinement, Policarpo et al. 2005). Heights are in level-0
// texel widths, >= 0, in the .r of a half-float texture (level 0 only), periodic. The steps,
// the special cases and the float32 operation order are spmm.core.parallax's.

// The loops' compile-time bounds (GLSL ES 3.00 wants constant loop limits); steps and
// refinements above them are clamped, on both sides.
#ifndef SPMM_PARALLAX_MAX_STEPS
#define SPMM_PARALLAX_MAX_STEPS 64
#endif
#ifndef SPMM_PARALLAX_MAX_REFINEMENTS
#define SPMM_PARALLAX_MAX_REFINEMENTS 8
#endif

// The height at uv: bilinear between texel centres ((j + 0.5) / W, (i + 0.5) / H), wrapped.
// Four texelFetch, not hardware filtering, whose weights have 8 bits or so.
// Twin of spmm.core.parallax.height_at.
float height_at(sampler2D heightMap, vec2 uv) {
	ivec2 n = textureSize(heightMap, 0);
	vec2 g = (uv - floor(uv)) * vec2(n) - 0.5;
	vec2 g0 = floor(g); // -1 ... size - 1: fract(uv) <= 1 after rounding
	vec2 f = g - g0;
	ivec2 i0 = ivec2(g0);
	ivec2 a = i0 + n * ivec2(lessThan(i0, ivec2(0)));
	ivec2 b = i0 + 1;
	b -= n * ivec2(greaterThanEqual(b, n));
	float h00 = texelFetch(heightMap, a, 0).r;
	float h01 = texelFetch(heightMap, ivec2(b.x, a.y), 0).r;
	float h10 = texelFetch(heightMap, ivec2(a.x, b.y), 0).r;
	float h11 = texelFetch(heightMap, b, 0).r;
	// a + f (b - a): exact at f = 0 and for equal corners (a plateau reads its own height).
	float top = h00 + f.x * (h01 - h00);
	float bottom = h10 + f.x * (h11 - h10);
	return top + f.y * (bottom - top);
}

// The uv of the surface point seen at reference-plane uv from view direction wo (unit,
// material frame): march from heightMax down in `steps` equal steps to the first height at or
// under the surface (the last step, at height 0, always is), then halve the bracket
// `refinements` times and take its middle. Not wrapped. 0 steps, heightMax <= 0 or wo.z <= 0:
// uv itself. Cost: at most steps - 1 + refinements height lookups, 4 texel fetches each.
// Twin of spmm.core.parallax.parallax_uv.
vec2 parallax_uv(sampler2D heightMap, vec2 uv, vec3 wo, float heightMax, int steps, int refinements) {
	int n = min(steps, SPMM_PARALLAX_MAX_STEPS);
	if (n <= 0 || !(heightMax > 0.0) || !(wo.z > 0.0)) {
		return uv;
	}
	vec2 t = wo.xy / wo.z / vec2(textureSize(heightMap, 0)); // uv per texel width of height
	float dz = heightMax / float(n);
	float lo = 0.0;
	for (int k = 1; k <= SPMM_PARALLAX_MAX_STEPS; k++) {
		if (k > n) break;
		lo = heightMax - float(k) * dz;
		if (k == n) break; // height 0: heights are >= 0, no lookup
		if (lo <= height_at(heightMap, uv + lo * t)) break;
	}
	float hi = lo + dz;
	for (int r = 1; r <= SPMM_PARALLAX_MAX_REFINEMENTS; r++) {
		if (r > refinements) break;
		float mid = 0.5 * (lo + hi);
		if (mid <= height_at(heightMap, uv + mid * t)) {
			lo = mid;
		} else {
			hi = mid;
		}
	}
	return uv + 0.5 * (lo + hi) * t;
}
