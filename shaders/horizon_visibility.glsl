// Mesoscale shadowing of issue 14 from a horizon map (after Max 1988, "Horizon mapping"): the
// horizon's elevation angle in 8 azimuth sectors, sector j at 2 pi j / 8 from +x (u) toward +y
// (v), in radians, in two half-float RGBA textures (sectors 0-3, 4-7). The light's elevation
// against the horizon in its azimuth, through a smoothstep of half-width softness radians (at
// least SPMM_HORIZON_MIN_SOFTNESS): 1 well above, 0 well below, 1/2 on it. The steps and the
// float32 operation order are spmm.core.horizon_visibility's.

// The narrowest edge, radians: softness 0 stays a continuous (and differentiable) step. The
// twin's min_softness.
#ifndef SPMM_HORIZON_MIN_SOFTNESS
#define SPMM_HORIZON_MIN_SOFTNESS 1e-4
#endif

// Visibility in [0, 1] of light direction wi (unit, material frame) over the texel's horizon
// angles a0123 (sectors 0-3) and a4567 (4-7); 0 below the horizon (wi.z <= 0).
// Twin of spmm.core.horizon_visibility.horizon_visibility.
float horizon_visibility(vec4 a0123, vec4 a4567, vec3 wi, float softness) {
	if (!(wi.z > 0.0)) {
		return 0.0;
	}
	// atan(0, 0) is undefined (GLSL ES 3.00, section 8.1); numpy's arctan2 gives 0 there.
	float phi = wi.x == 0.0 && wi.y == 0.0 ? 0.0 : atan(wi.y, wi.x);
	phi = phi < 0.0 ? phi + 6.283185307179586 : phi;
	float f = phi / 0.7853981633974483; // sector widths
	float whole = floor(f);
	int j0 = int(whole) % 8; // f = 8 where phi rounds to 2 pi: sector 0
	int j1 = (j0 + 1) % 8;
	float a = f - whole;
	float angles[8] = float[8](a0123.x, a0123.y, a0123.z, a0123.w, a4567.x, a4567.y, a4567.z, a4567.w);
	float horizon = (1.0 - a) * angles[j0] + a * angles[j1];
	float beta = atan(wi.z, length(wi.xy));
	float s = max(softness, SPMM_HORIZON_MIN_SOFTNESS);
	float t = clamp((beta - horizon + s) / (2.0 * s), 0.0, 1.0);
	return t * t * (3.0 - 2.0 * t);
}
