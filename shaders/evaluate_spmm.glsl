// One SPMM texel: its lobes plus the cluster's residual (Silva et al. 2012, eq. 2; Wu et al.
// 2011, eq. 2), step by step as spmm.core.evaluate does it.
//
// Specialisation, so that a shader holds only what a material uses: SPMM_MAX_LOBES lobes at most
// (the loop bound, at most SPMM_MAX_LOBES_PER_TEXEL), SPMM_RESIDUAL_MODE 0 none / 1 mean /
// 2 mean + LPCA, SPMM_LPCA components used, SPMM_FAMILY_<NAME> per family. What does not depend
// on the light (the texel fetch, the view triangle and weights, LPCA coefficients) is done once
// per fragment in spmm_prepare_texel (Silva et al. 2012, section 3.1); spmm_light adds what each
// light needs.
//
// The lobes (issue 18): Silva et al. 2012 also hoist each lobe's fetches, frame and view
// direction out of the light loop, into per-fragment arrays. On SwiftShader those arrays, read
// with the lobe loop's index, live in memory, and reading them back cost more than fetching the
// lobe again: `npm run bench` measured the frame 0.6-0.7x as long at one light, and shorter at
// every count up to 8, with lobe_sum_packed fetching its lobes itself (as its numpy twin does).
// SPMM_HOIST_LOBES 1 compiles the hoisted arrays instead (the benchmark's row for it; a GPU whose
// compiler keeps such arrays in registers may prefer it at many lights). The texel is any level's
// (the atlases of the prefiltered pyramid, issue 13): select_texel (texel_select.glsl) picks one
// per sample for stochastic filtering, nearest_texel the level-0 texel under uv.
//
// SPMM_UNOPTIMISED (benchmarks only; absent or 0 in the viewer) compiles the unoptimised shader
// of Silva et al. 2012 instead, for `npm run bench` to show what each optimisation buys. Bit flags:
// 1 every texel runs SPMM_MAX_LOBES lobes whatever its lobe count (the count layers are zero
// weights, so the value is the same), 2 the linear triangle search (SPMM_TRIANGLE_LOOKUP 0),
// 4 everything recomputed for every light (texel fetches, lobe frames, the view triangle and
// weights inside the light loop). 7 is the paper's unoptimised shader. 8 (issue 18) visits every
// hull edge for every direction (direction_weights.glsl), as before its inside circle.
//
// SPMM_BENCH_SKIP (benchmarks only, the cost breakdown of issue 18; absent or 0 in the viewer)
// replaces a triangle lookup by fixed ids and weights, so that the frame without it shows what
// it costs (the values are then wrong): 1 the light's, 2 the view's.
#ifndef SPMM_BENCH_SKIP
#define SPMM_BENCH_SKIP 0
#endif
#ifndef SPMM_HOIST_LOBES
#define SPMM_HOIST_LOBES 0
#endif
#ifndef SPMM_UNOPTIMISED
#define SPMM_UNOPTIMISED 0
#endif
#if (SPMM_UNOPTIMISED & 2) != 0
#undef SPMM_TRIANGLE_LOOKUP
#define SPMM_TRIANGLE_LOOKUP 0
#endif
#include "constants.glsl"
#include "spmm_uniforms.glsl"
#include "lobe_frame.glsl"
#include "evaluate_lobe_local.glsl"
#include "edit_lobe_params.glsl"
#include "direction_weights.glsl"

// The lobe texture has one layer a lobe slot, at most SPMM_MAX_LOBES_PER_TEXEL (the manifest
// schema's model.maxLobes maximum).
#if SPMM_MAX_LOBES > SPMM_MAX_LOBES_PER_TEXEL
#error SPMM_MAX_LOBES is above SPMM_MAX_LOBES_PER_TEXEL, maxLobesPerTexel of schemas/constants.json
#endif

// One lobe slot of a texel: its weight, family, parameters (roughness-edited) and frame.
struct SPMMLobe {
	vec3 weight;
	int family;
	vec3 params;
	mat3 frame;
};

// Lobe slot j of atlas texel xy: the lobe texture's layer j, then the lobe table's two texels.
SPMMLobe spmm_lobe(ivec2 xy, int j) {
	uvec4 slot = texelFetch(spmmLobes, ivec3(xy, j), 0);
	SPMMLobe lobe;
	lobe.weight = vec3(unpackHalf2x16(slot.r).x, unpackHalf2x16(slot.g).x, unpackHalf2x16(slot.b).x);
	int index = int(slot.a);
	// Lobe table: SPMM_TEXELS_PER_LOBE texels a lobe, SPMM_LOBES_PER_ROW lobes a row.
	ivec2 at = ivec2(SPMM_TEXELS_PER_LOBE * (index % SPMM_LOBES_PER_ROW), index / SPMM_LOBES_PER_ROW);
	vec4 a = texelFetch(spmmLobeTable, at, 0);
	vec4 b = texelFetch(spmmLobeTable, at + ivec2(1, 0), 0);
	lobe.family = int(a.x + 0.5);
	lobe.params = spmmRoughnessScale == 1.0 ? a.yzw : edit_lobe_params(lobe.family, a.yzw, spmmRoughnessScale);
	lobe.frame = lobe_frame(b.xyz, b.w);
	return lobe;
}

struct SPMMFragment {
	ivec3 texel; // atlas x, atlas y, level
	int cluster; // level-local
	int count;
	int residualBase; // the residual layer of the cluster's mean
	int lpcaCount; // LPCA terms used: min(SPMM_LPCA, the level's K)
	vec3 wo;
	DirectionWeights view;
#if SPMM_HOIST_LOBES
	vec3 weight[SPMM_MAX_LOBES];
	int family[SPMM_MAX_LOBES];
	vec3 params[SPMM_MAX_LOBES];
	mat3 frame[SPMM_MAX_LOBES];
	vec3 woLocal[SPMM_MAX_LOBES];
#endif
#if SPMM_LPCA > 0
	float lpca[SPMM_LPCA];
#endif
};

// The level-0 texel under texture coordinates uv, which repeat (the nearest filter, and the
// texel of today's path): (atlas x, atlas y, level 0).
// Twin of spmm.core.evaluate.nearest_texel.
ivec3 nearest_texel(vec2 uv) {
	ivec4 rect = spmmLevelRect[0];
	ivec2 t = clamp(ivec2(fract(uv) * vec2(rect.zw)), ivec2(0), rect.zw - 1);
	return ivec3(rect.xy + t, 0);
}

// The light-independent work of a fragment that reads atlas texel texel.xy of level texel.z
// (select_texel or nearest_texel), seen from direction wo (material frame): the level's residual
// layers start at spmmLevelResidual[level].x, and its LPCA loop stops at its own K.
// Twin of spmm.core.evaluate.spmm_prepare_texel.
#if (SPMM_UNOPTIMISED & 4) != 0
// Unoptimised: spmm_prepare_texel only records the texel and wo; spmm_light runs
// spmm_fetch_texel (the optimised spmm_prepare_texel, under another name) again for every light.
SPMMFragment spmm_prepare_texel(ivec3 texel, vec3 wo) {
	SPMMFragment f;
	f.texel = texel;
	f.wo = wo;
	return f;
}

SPMMFragment spmm_fetch_texel(ivec3 texel, vec3 wo) {
#else
SPMMFragment spmm_prepare_texel(ivec3 texel, vec3 wo) {
#endif
	SPMMFragment f;
	f.texel = texel;
	uvec2 t = texelFetch(spmmTexels, texel.xy, 0).rg;
	f.cluster = int(t.r);
#if (SPMM_UNOPTIMISED & 1) != 0
	f.count = SPMM_MAX_LOBES;
#else
	f.count = min(int(t.g), SPMM_MAX_LOBES);
#endif
	ivec2 residual = spmmLevelResidual[texel.z];
	f.residualBase = residual.x + f.cluster * (1 + residual.y);
	f.lpcaCount = min(SPMM_LPCA, residual.y);
	f.wo = wo;
#if SPMM_HOIST_LOBES
	for (int j = 0; j < SPMM_MAX_LOBES; j++) {
		f.weight[j] = vec3(0.0);
		f.family[j] = -1;
		f.params[j] = vec3(0.0);
		f.frame[j] = mat3(1.0);
		f.woLocal[j] = wo;
		if (j >= f.count) {
			continue;
		}
		SPMMLobe lobe = spmm_lobe(texel.xy, j);
		f.weight[j] = lobe.weight;
		f.family[j] = lobe.family;
		f.params[j] = lobe.params;
		f.frame[j] = lobe.frame;
		f.woLocal[j] = to_local(lobe.frame, wo);
	}
#endif
#if SPMM_RESIDUAL_MODE > 0
#if (SPMM_BENCH_SKIP & 2) != 0
	f.view = DirectionWeights(ivec3(0, 1, 2), vec3(0.2, 0.3, 0.5) * wo.z);
#else
	f.view = direction_weights(wo, spmmViewTable, spmmViewSections, spmmViewShape);
#endif
#else
	f.view = DirectionWeights(ivec3(0), vec3(0.0));
#endif
#if SPMM_LPCA > 0
	for (int k = 0; k < SPMM_LPCA; k++) {
		// Channels beyond the level's K are zero in the atlas; the bound keeps that explicit.
		f.lpca[k] = k < f.lpcaCount ? texelFetch(spmmLpca, ivec3(texel.xy, k / 4), 0)[k % 4] : 0.0;
	}
#endif
	return f;
}

// The light-independent work of a fragment at texture coordinates uv seen from direction wo
// (material frame), with the nearest filter: spmm_prepare_texel(nearest_texel(uv), wo).
// Twin of spmm.core.evaluate.spmm_prepare.
SPMMFragment spmm_prepare(vec2 uv, vec3 wo) {
	return spmm_prepare_texel(nearest_texel(uv), wo);
}

// Sum of the texel's lobes, weight times rho_j(wi, wo), for a light direction wi.
// Twin of spmm.core.evaluate.lobe_sum_packed.
vec3 lobe_sum_packed(SPMMFragment f, vec3 wi) {
	vec3 sum = vec3(0.0);
	for (int j = 0; j < SPMM_MAX_LOBES; j++) {
		if (j >= f.count) {
			break;
		}
#if SPMM_HOIST_LOBES
		sum += f.weight[j] * evaluate_lobe_local(f.family[j], f.params[j], to_local(f.frame[j], wi), f.woLocal[j]);
#else
		SPMMLobe lobe = spmm_lobe(f.texel.xy, j);
		sum += lobe.weight * evaluate_lobe_local(lobe.family, lobe.params, to_local(lobe.frame, wi), to_local(lobe.frame, f.wo));
#endif
	}
	return sum;
}

#if SPMM_RESIDUAL_MODE > 0
// Mean residual plus the texel's LPCA terms, interpolated with the 3 x 3 direction weights.
// Twin of spmm.core.evaluate.residual_packed.
vec3 residual_packed(SPMMFragment f, DirectionWeights light) {
	vec3 sum = vec3(0.0);
	int base = f.residualBase;
	for (int a = 0; a < 3; a++) {
		for (int b = 0; b < 3; b++) {
			float w = light.weights[a] * f.view.weights[b];
			if (w == 0.0) {
				continue; // the sample would be multiplied by 0: skip its fetches
			}
			ivec2 at = ivec2(f.view.ids[b], light.ids[a]);
			vec3 value = texelFetch(spmmResidual, ivec3(at, base), 0).rgb;
#if SPMM_RESIDUAL_MODE > 1 && SPMM_LPCA > 0
			for (int k = 0; k < SPMM_LPCA; k++) {
				if (k < f.lpcaCount) { // the next layers belong to the level's next cluster
					value += f.lpca[k] * texelFetch(spmmResidual, ivec3(at, base + 1 + k), 0).rgb;
				}
			}
#endif
			sum += w * value;
		}
	}
	return sum;
}
#endif

// Reflected radiance for unit irradiance from direction wi (material frame), clamped at 0.
// Twin of spmm.core.evaluate.spmm_light.
vec3 spmm_light(SPMMFragment f, vec3 wi) {
	if (wi.z <= 0.0 || f.wo.z <= 0.0) {
		return vec3(0.0);
	}
#if (SPMM_UNOPTIMISED & 4) != 0
	// wi.z > 2 never holds for a unit vector: the term only ties the texel work to the light, so
	// that no compiler hoists it out of the light loop (the shader of Silva et al. 2012 repeats it
	// per light).
	f = spmm_fetch_texel(f.texel + ivec3(wi.z > 2.0 ? 1 : 0, 0, 0), f.wo);
#endif
	vec3 value = lobe_sum_packed(f, wi);
#if SPMM_RESIDUAL_MODE > 0
#if (SPMM_BENCH_SKIP & 1) != 0
	DirectionWeights light = DirectionWeights(ivec3(0, 1, 2), vec3(0.2, 0.3, 0.5) * wi.z);
#else
	DirectionWeights light = direction_weights(wi, spmmLightTable, spmmLightSections, spmmLightShape);
#endif
	value += spmmResidualStrength * residual_packed(f, light);
#endif
	return max(spmmTint * value, vec3(0.0));
}

// spmm_light(spmm_prepare(uv, wo), wi): one fragment under one light.
// Twin of spmm.core.evaluate.evaluate_spmm.
vec3 evaluate_spmm(vec2 uv, vec3 wi, vec3 wo) {
	return spmm_light(spmm_prepare(uv, wo), wi);
}
