// Random numbers for stochastic texture filtering (Pharr et al. 2024, "Filtering After Shading
// With Stochastic Texture Filtering"; issue 13): a hash of the pixel and the sample index, so that
// every run draws the same numbers and a converged image is byte-identical.

// pcg4d (Jarzynski and Olano 2020, "Hash Functions for GPU Rendering", JCGT 9(3)): an LCG step,
// then the words mixed into each other twice around a xorshift. uint arithmetic wraps modulo 2^32
// (GLSL ES 3.00, section 5.9).
// Twin of spmm.core.random.pcg4d.
uvec4 pcg4d(uvec4 v) {
	v = v * 1664525u + 1013904223u;
	v.x += v.y * v.w;
	v.y += v.z * v.x;
	v.z += v.x * v.y;
	v.w += v.y * v.z;
	v ^= v >> 16u;
	v.x += v.y * v.w;
	v.y += v.z * v.x;
	v.z += v.x * v.y;
	v.w += v.y * v.z;
	return v;
}

// Four uniform numbers in [0, 1) for a pixel and a sample index: each word's top 24 bits times
// 2^-24, exact in float32 (float(v) / 2^32 would round the largest words up to 1.0).
// Twin of spmm.core.random.spmm_random.
vec4 spmm_random(uvec2 pixel, uint sampleIndex) {
	uvec4 h = pcg4d(uvec4(pixel, sampleIndex, 0u));
	return vec4(h >> 8u) * (1.0 / 16777216.0);
}
