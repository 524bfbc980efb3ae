// Barycentric coordinates over a projected direction set (Silva et al. 2012, section 3.1, eq. 3)
// and the linear triangle search; the faster lookups are in triangle_lookup.glsl, the weights of a
// direction (with the policy outside the measured hull) in direction_weights.glsl.
//
// One RGBA32F table per direction set (src/material/directionTables.js), 256 texels a row, texel i
// at (i % 256, i / 256); `sections` holds the first texel of each section after the triangles
// ("layout" is a reserved word in GLSL ES 3.00), and a section's count is the gap to the next:
//   [0, s.x)    triangles, 4 texels each, the 16 floats of Silva et al. 2012, section 3.1:
//               T^-1 row major; v1.xy, v2.xy; v3.xy, id1, id2; id3, 0, 0, 0
//   [s.x, s.y)  hull edges (nx, ny, d, 0), n.p = d on the edge; the first's w: the squared radius
//               of the circle inside the hull (direction_weights.glsl skips the edges inside it)
//   [s.y, s.z)  grid offsets, 4 a texel: cell c lists entries offsets[c] .. offsets[c+1] - 1
//   [s.z, s.w)  grid lists of triangle ids, 4 a texel
//   [s.w, ...)  map: (shape.z + 3) / 4 texels per cell, its candidate ids, -1 after the last
// shape: x grid resolution, y map resolution, z map candidates (the longest list of the map).

// Same tolerance as spmm.core.interpolation.INSIDE_EPSILON.
const float SPMM_INSIDE_EPSILON = 1e-5;
// Texel i of a table 256 texels wide (src/material/directionTables.js TABLE_WIDTH).
#define SPMM_TABLE_TEXEL(table, i) texelFetch(table, ivec2((i) & 255, (i) >> 8), 0)
// Scalar j of a section of 4 scalars a texel that starts at texel base.
#define SPMM_TABLE_SCALAR(table, base, j) SPMM_TABLE_TEXEL(table, (base) + ((j) >> 2))[(j) & 3]

// g(p) = max over hull edges of n.p / d: <= 1 inside the convex hull.
// Twin of spmm.core.interpolation.hull_gauge.
float hull_gauge(vec2 p, sampler2D table, ivec4 sections) {
	float g = -1e30;
	for (int e = sections.x; e < sections.y; e++) {
		vec3 edge = SPMM_TABLE_TEXEL(table, e).xyz;
		g = max(g, dot(edge.xy, p) / edge.z);
	}
	return g;
}

// (lambda1, lambda2, lambda3) of p in triangle t: lambda1,2 = T^-1 (p - v3) (Silva et al. 2012,
// eq. 3).
// Twin of spmm.core.interpolation.triangle_barycentric.
vec3 triangle_barycentric(vec2 p, sampler2D table, int t) {
	vec4 tinv = SPMM_TABLE_TEXEL(table, 4 * t);
	vec2 d = p - SPMM_TABLE_TEXEL(table, 4 * t + 2).xy;
	vec2 l12 = vec2(dot(tinv.xy, d), dot(tinv.zw, d));
	return vec3(l12, 1.0 - l12.x - l12.y);
}

// Whether every barycentric coordinate is >= -SPMM_INSIDE_EPSILON.
// Twin of spmm.core.interpolation.inside_triangle.
bool inside_triangle(vec3 lambda) {
	return all(greaterThanEqual(lambda, vec3(-SPMM_INSIDE_EPSILON)));
}

// First triangle whose barycentric coordinates are all >= -eps, or -1; lambda receives them.
// The linear search over every triangle (the unoptimised shader of Silva et al. 2012).
// Twin of spmm.core.interpolation.find_triangle.
int find_triangle(vec2 p, sampler2D table, ivec4 sections, out vec3 lambda) {
	int count = sections.x >> 2;
	for (int t = 0; t < count; t++) {
		lambda = triangle_barycentric(p, table, t);
		if (inside_triangle(lambda)) {
			return t;
		}
	}
	lambda = vec3(0.0);
	return -1;
}
