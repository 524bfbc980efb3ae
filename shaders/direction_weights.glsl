// The direction ids and barycentric weights of a direction in a measured set (Silva et al. 2012,
// section 3.1, eq. 3), with a policy outside the measured hull that is continuous at the hull's
// boundary: the point moves radially onto the boundary and the weights fade to 0 at the horizon
// (spmm.core.interpolation's module docstring has the reasoning).
#include "triangle_lookup.glsl"

struct DirectionWeights {
	ivec3 ids;
	vec3 weights;
};

// Direction ids and weights of a unit direction w (local frame) in the set of `table`; the
// triangle comes from the lookup SPMM_TRIANGLE_LOOKUP selects (all three give the same).
// Twin of spmm.core.interpolation.direction_weights.
DirectionWeights direction_weights(vec3 w, sampler2D table, ivec4 sections, ivec3 shape) {
	DirectionWeights result = DirectionWeights(ivec3(0), vec3(0.0));
	if (w.z <= 0.0) {
		return result; // a BTF holds no value below the horizon: the weights are 0 there
	}
	vec2 p = w.xy;
	float attenuation = 1.0;
	float g = 0.0;
#if !defined(SPMM_UNOPTIMISED) || (SPMM_UNOPTIMISED & 8) == 0
	// Inside the circle whose squared radius the first hull edge's w holds (insideRadius2,
	// src/material/directionTables.js) the gauge is <= 1 without visiting the edges: the edge
	// loop is a fetch an edge (24 at UBO2003's 81 directions) and most directions are inside
	// (issue 18). The branch taken is the same, so the weights are too.
	if (sections.y > sections.x && dot(p, p) > SPMM_TABLE_TEXEL(table, sections.x).w)
#endif
		g = hull_gauge(p, table, sections);
	if (g > 1.0) {
		// Outside the measured hull: move radially onto the boundary, fade to 0 at the horizon.
		p /= g;
		float zb = sqrt(max(1.0 - dot(p, p), 1e-12));
		attenuation = clamp(w.z / zb, 0.0, 1.0);
	}
	vec3 lambda;
	int t = find_triangle_lookup(p, table, sections, shape, lambda);
	if (t < 0) {
		return result;
	}
	vec4 v3 = SPMM_TABLE_TEXEL(table, 4 * t + 2);
	float id3 = SPMM_TABLE_TEXEL(table, 4 * t + 3).x;
	result.ids = ivec3(int(v3.z), int(v3.w), int(id3));
	result.weights = lambda * attenuation;
	return result;
}
