// Relief method reprojection (issue 14; docs/parallax.md, "Reprojection"): where the surface
// point s, at height hs, appears in the images of the measured view v: s - hs * t(v), t(v) =
// (v.x / v.z / W, v.y / v.z / H) (the rectification's shift), no shift for v.z <= 0. Reading each
// view vertex of the pixel's view there follows the surface point across the measured views,
// resampling the measured data once (FACTS.md, "Parallax and resampling").
// size: the height field's (W, H).
// Twin of spmm.core.reprojection.vertex_point.
vec2 vertex_point(vec2 s, float hs, vec3 v, ivec2 size) {
	vec2 t = v.z > 0.0 ? vec2(v.x / v.z / float(size.x), v.y / v.z / float(size.y)) : vec2(0.0);
	return vec2(s.x - hs * t.x, s.y - hs * t.y);
}

// The measured view direction `id` from spmmViewPoints (texel i at (i % 256, i / 256): its x, y;
// z from the unit length), as spmm.core.reprojection.view_points computes it.
// Twin of spmm.core.reprojection.view_point.
vec3 view_point(highp sampler2D points, int id) {
	vec2 xy = texelFetch(points, ivec2(id % 256, id / 256), 0).xy;
	return vec3(xy, sqrt(max(1.0 - dot(xy, xy), 0.0)));
}
