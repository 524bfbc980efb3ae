// Which texel of which pyramid level a sample reads: stochastic texture filtering (Pharr, Wronski,
// Salvi, Fajardo, "Filtering After Shading With Stochastic Texture Filtering", I3D 2024; issue
// 13). Blending an SPMM's parameters is wrong (the lobes and the residual are nonlinear in them),
// so each sample picks ONE texel at random with the filter's weights and shades it; the mean over
// samples and frames is the filtered shading. Bilinear up close; trilinear over the prefiltered
// pyramid and anisotropic (a box along the footprint's major axis) far away. The steps, the
// special cases and the float32 operation order are spmm.core.texel_select's. bilinear_texels
// gives the filter `bilinear` its four texels and weights (the exact blend, a reference).
#include "constants.glsl"
#include "spmm_uniforms.glsl"

// Infinity or NaN: the exponent bits all set. Read from the bits, since a compiler may assume
// finite floats and fold isnan() and x != x away.
// Twin of spmm.core.texel_select.not_finite.
bvec2 not_finite(vec2 v) {
	return equal(floatBitsToUint(v) & 0x7f800000u, uvec2(0x7f800000u));
}

// NaN: the exponent bits all set and some mantissa bits.
// Twin of spmm.core.texel_select.is_nan.
bvec2 is_nan(vec2 v) {
	bvec2 special = not_finite(v);
	bvec2 mantissa = notEqual(floatBitsToUint(v) & 0x007fffffu, uvec2(0u));
	return bvec2(special.x && mantissa.x, special.y && mantissa.y);
}

// (atlas x, atlas y, level) for texture coordinates uv, their screen derivatives dx = dFdx(uv)
// and dy = dFdy(uv), and four uniform numbers xi in [0, 1) (spmm_random).
// Twin of spmm.core.texel_select.select_texel.
ivec3 select_texel(vec2 uv, vec2 dx, vec2 dy, vec4 xi) {
	ivec4 base = spmmLevelRect[0];
	if (any(not_finite(uv))) {
		return ivec3(base.xy, 0); // no position to filter around: texel (0, 0) of level 0
	}
	vec2 size0 = vec2(base.zw);
	vec2 a = dx * size0; // the footprint's axes in level-0 texels
	vec2 b = dy * size0;
	bool nan = any(is_nan(a)) || any(is_nan(b));
	float la = length(a);
	float lb = length(b);
	float majorLength = max(la, lb);
	vec2 major = la >= lb ? a : b;
	float minorLength = max(min(la, lb), majorLength / SPMM_MAX_ANISOTROPY);
	// Infinite derivatives, or lengths that overflow: the coarsest level, no jitter.
	bool coarsest = !nan && not_finite(vec2(majorLength)).x;
	bool ok = !nan && !coarsest;
	vec2 offset = ok ? (xi.z - 0.5) * major : vec2(0.0);
	// log2 is undefined at 0 (GLSL ES 3.00, section 8.2): zero derivatives are level 0.
	float lod = ok && minorLength > 0.0 ? log2(minorLength) + spmmLodBias : 0.0;
	lod = coarsest ? float(SPMM_LEVELS - 1) : lod;
	lod = clamp(lod, 0.0, float(SPMM_LEVELS - 1));
	float whole = floor(lod);
	int level = min(int(whole) + (xi.w < lod - whole ? 1 : 0), SPMM_LEVELS - 1);
	ivec4 rect = spmmLevelRect[level];
	vec2 size = vec2(rect.zw);
	vec2 centre = (uv - floor(uv)) * size0;
	vec2 p = (centre + offset) * (size / size0) - 0.5;
	vec2 q = floor(p + xi.xy);
	// Wrap (uv repeats). q is a whole number: q - size * floor(q / size) is exact below 2^24, and
	// the fix-ups undo a quotient that the GPU's division (2.5 ulp) rounded across a whole number.
	vec2 w = q - size * floor(q / size);
	w = mix(w, w - size, greaterThanEqual(w, size));
	w = mix(w, w + size, lessThan(w, vec2(0.0)));
	w = mix(w, vec2(0.0), not_finite(w));
	ivec2 t = ivec2(clamp(w, vec2(0.0), size - 1.0));
	return ivec3(rect.xy + t, level);
}

// The filter `bilinear` (SPMM_FILTER 2): the four level-0 texels around uv, centres at
// (i + 0.5) / size, wrapped, in the order (x0, y0), (x1, y0), (x0, y1), (x1, y1), and their
// bilinear weights. spmm.frag.glsl shades all four and blends them: filtering after shading
// exactly, 4 texel evaluations a sample (the close-up reference of issue 13).
struct BilinearTexels {
	ivec3 texel[4]; // atlas x, atlas y, level 0
	vec4 weight;
};

// A NaN or infinite uv gives texel (0, 0) with weight 1 (select_texel's choice).
// Twin of spmm.core.texel_select.bilinear_texels.
BilinearTexels bilinear_texels(vec2 uv) {
	ivec4 rect = spmmLevelRect[0];
	vec2 size = vec2(rect.zw);
	vec2 centre = any(not_finite(uv)) ? vec2(0.5) : (uv - floor(uv)) * size;
	vec2 p = centre - 0.5;
	vec2 low = floor(p); // -1 ... size - 1: fract(uv) <= 1 after rounding
	vec2 f = p - low; // the weights of the next column and row
	ivec2 i0 = ivec2(low);
	ivec2 a = i0 + rect.zw * ivec2(lessThan(i0, ivec2(0)));
	ivec2 b = i0 + 1;
	b -= rect.zw * ivec2(greaterThanEqual(b, rect.zw));
	vec2 g = 1.0 - f;
	BilinearTexels t;
	t.texel[0] = ivec3(rect.xy + ivec2(a.x, a.y), 0);
	t.texel[1] = ivec3(rect.xy + ivec2(b.x, a.y), 0);
	t.texel[2] = ivec3(rect.xy + ivec2(a.x, b.y), 0);
	t.texel[3] = ivec3(rect.xy + ivec2(b.x, b.y), 0);
	t.weight = vec4(g.x * g.y, f.x * g.y, g.x * f.y, f.x * f.y);
	return t;
}
