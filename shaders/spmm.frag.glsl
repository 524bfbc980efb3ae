// SPMMMaterial fragment stage: the SPMM under every directional light of the scene. The view
// work (texel fetches, lobe frames, view triangle) runs once per fragment, then each light adds
// its lobe evaluations and residual lookup (Silva et al. 2012, section 3.1). One texel a
// fragment: with SPMM_FILTER 1 the one stochastic filtering picks for this pixel and sample
// (Pharr et al. 2024; issue 13), with SPMM_FILTER 0 the level-0 texel under the uv (nearest).
// SPMM_FILTER 2 (bilinear) shades the four level-0 texels around the uv and blends them with
// the bilinear weights: filtering after shading exactly, at 4 texel evaluations a fragment (the
// benchmark's close-up reference).
//
// Relief (issue 14; src/material/spmmDefines.js): with SPMM_PARALLAX the fragment first marches
// the view ray down the height field to the surface point it shows (parallax_uv; view-dependent
// displacement, Wang et al. 2003), and every filter picks its texels around that uv; the
// screen derivatives stay those of vUv (the footprint is the pixel's). With SPMM_SHADOWING each
// light is multiplied by the horizon visibility of the level-0 texel under that uv (the pixel's
// surface point decides the shadow, the same for the four texels of the bilinear filter).
//
// Under real light (issue 15; src/viewer/EnvironmentLighting.js): SPMM_ENV_LIGHTS directional
// lights stand for the environment: its median-cut regions' lights (Debevec 2005) while
// interacting and on the first sample, fresh importance-sampled directions, one per region, on
// every later sample of the accumulation. They run through the same light loop as three's lights
// (the cost is linear in their number). three's directional lights that cast shadows are
// multiplied by their shadow map's filtered visibility (three's getShadow, PCF), computed once a
// fragment in main.
#include "constants.glsl"
#include "evaluate_spmm.glsl"
#include "random.glsl"
#include "texel_select.glsl"
#if SPMM_PARALLAX
#include "parallax.glsl"
#endif
#if SPMM_PARALLAX == 2
#include "reprojection.glsl"
#endif
#if SPMM_SHADOWING
#include "horizon_visibility.glsl"
#endif

// GLSL3 ShaderMaterials declare their own output; three's chunks write gl_FragColor.
layout(location = 0) out highp vec4 pc_fragColor;
#define gl_FragColor pc_fragColor

#include <common>
#include <packing>
#include <lights_pars_begin>
#include <shadowmap_pars_fragment>

#if SPMM_ENV_LIGHTS > 0
// World-space directions towards the environment's lights and their colours (radiance times solid
// angle, or the importance sampling estimator's weight; already times the environment intensity).
uniform vec3 spmmEnvDirections[SPMM_ENV_LIGHTS];
uniform vec3 spmmEnvColors[SPMM_ENV_LIGHTS];
#endif
#if SPMM_ENV_SHADOWS > 0
// The first SPMM_ENV_SHADOWS environment lights (the strongest of the median cut, and on later
// samples the importance-sampled light of each one's region) are multiplied by the shadow map of
// three's directional light spmmEnvShadowOffset + i: a shadow-only light in the median cut's
// direction (src/viewer/Viewer.js, docs/shadows.md).
uniform int spmmEnvShadowOffset;
#endif

#if NUM_DIR_LIGHTS > 0
// The shadow-map visibility of each of three's directional lights at this fragment (1 for a
// light without a shadow map), set once in main: sampler arrays need constant indices.
float spmmLightShadow[NUM_DIR_LIGHTS];
#endif

// The viewer holds at most SPMM_MAX_LIGHTS lights (the scene schema's lights maxItems), and
// SPMM_ENV_SHADOWS shadow-only lights for the environment's strongest lights (issue 15).
#if NUM_DIR_LIGHTS > SPMM_MAX_LIGHTS + SPMM_ENV_SHADOWS
#error NUM_DIR_LIGHTS is above SPMM_MAX_LIGHTS, maxLights of schemas/constants.json
#endif

in vec2 vUv;
in vec3 vWorldPosition;
in vec3 vWorldNormal;
in vec4 vWorldTangent;

// Radiance of atlas texel texel (nearest_texel, select_texel, bilinear_texels) seen from wo
// (material frame) under every directional light of the scene, whose directions toLocal turns
// from world into the material frame. horizon: the horizon angles (sectors 0-3, 4-7) of the
// pixel's surface point; with SPMM_SHADOWING each light's spmm_light is multiplied by its
// horizon_visibility (issue 14), else they are unused. The twin takes them as `horizon`, the
// (..., 8) angles or None, and multiplies each light's spmm_light by
// spmm.core.horizon_visibility.horizon_visibility(horizon, wi, the manifest's relief.softness)
// where the knobs compile shadowing in (value x V). The twin's lights are three's directional
// lights (colour times the shadow map's visibility, spmmLightShadow) followed by the environment's
// (issue 15).
// Twin of spmm.core.evaluate.shade_texel.
vec3 shade_texel(ivec3 texel, vec3 wo, mat3 toLocal, vec4 horizon[2]) {
	SPMMFragment f = spmm_prepare_texel(texel, wo);
	vec3 radiance = vec3(0.0);
#if NUM_DIR_LIGHTS > 0
	for (int i = 0; i < NUM_DIR_LIGHTS; i++) {
		// three gives directions in view space; v * viewMatrix applies the inverse rotation.
		vec3 toLight = normalize((vec4(directionalLights[i].direction, 0.0) * viewMatrix).xyz);
		vec3 wi = toLocal * toLight;
		vec3 value = spmm_light(f, wi);
#if SPMM_SHADOWING
		value *= horizon_visibility(horizon[0], horizon[1], wi, spmmHorizonSoftness);
#endif
		radiance += value * directionalLights[i].color * spmmLightShadow[i];
	}
#endif
#if SPMM_ENV_LIGHTS > 0
	for (int i = 0; i < SPMM_ENV_LIGHTS; i++) {
		vec3 wi = toLocal * spmmEnvDirections[i];
		vec3 value = spmm_light(f, wi);
#if SPMM_SHADOWING
		value *= horizon_visibility(horizon[0], horizon[1], wi, spmmHorizonSoftness);
#endif
#if SPMM_ENV_SHADOWS > 0 && NUM_DIR_LIGHTS > 0
		if (i < SPMM_ENV_SHADOWS) {
			value *= spmmLightShadow[spmmEnvShadowOffset + i];
		}
#endif
		radiance += value * spmmEnvColors[i];
	}
#endif
	return radiance;
}

#if SPMM_PARALLAX == 2
// shade_texel (without shadowing) with the fragment's view weights replaced by `weights` at the
// view ids `ids`: the reprojection's one view vertex at a time.
// Twin of spmm.core.evaluate.shade_vertex.
vec3 shade_vertex(ivec3 texel, vec3 wo, mat3 toLocal, ivec3 ids, vec3 weights) {
	SPMMFragment f = spmm_prepare_texel(texel, wo);
	f.view = DirectionWeights(ids, weights);
	vec3 radiance = vec3(0.0);
#if NUM_DIR_LIGHTS > 0
	for (int i = 0; i < NUM_DIR_LIGHTS; i++) {
		vec3 toLight = normalize((vec4(directionalLights[i].direction, 0.0) * viewMatrix).xyz);
		radiance += spmm_light(f, toLocal * toLight) * directionalLights[i].color * spmmLightShadow[i];
	}
#endif
#if SPMM_ENV_LIGHTS > 0
	for (int i = 0; i < SPMM_ENV_LIGHTS; i++) {
		vec3 value = spmm_light(f, toLocal * spmmEnvDirections[i]) * spmmEnvColors[i];
#if SPMM_ENV_SHADOWS > 0 && NUM_DIR_LIGHTS > 0
		if (i < SPMM_ENV_SHADOWS) {
			value *= spmmLightShadow[spmmEnvShadowOffset + i];
		}
#endif
		radiance += value;
	}
#endif
	return radiance;
}

// Relief method reprojection (docs/parallax.md): the fragment's radiance with view vertex b of
// wo read at the texel(s) the filter chooses at vertex_point(s, hs, v_b), its residual at view
// vertex b alone (weighted by the vertices' total), blended by w_b / total. s: the marched
// surface point; xi: the stochastic filter's numbers, the same for the three vertices.
// Twin of spmm.core.evaluate.reprojected_shade.
vec3 reprojected_shade(vec2 s, vec3 wo, mat3 toLocal, vec4 xi) {
	float hs = height_at(spmmHeight, s);
	DirectionWeights view = direction_weights(wo, spmmViewTable, spmmViewSections, spmmViewShape);
	float total = view.weights.x + view.weights.y + view.weights.z;
	vec3 radiance = vec3(0.0);
	for (int b = 0; b < 3; b++) {
		float w = view.weights[b];
		if (!(w > 0.0)) {
			continue;
		}
		vec2 p = vertex_point(s, hs, view_point(spmmViewPoints, view.ids[b]), textureSize(spmmHeight, 0));
		vec3 only = vec3(0.0);
		only[b] = total;
		vec3 value = vec3(0.0);
#if SPMM_FILTER == 2
		BilinearTexels around = bilinear_texels(p);
		for (int k = 0; k < 4; k++) {
			if (around.weight[k] > 0.0) {
				value += around.weight[k] * shade_vertex(around.texel[k], wo, toLocal, view.ids, only);
			}
		}
#elif SPMM_FILTER == 1
		value = shade_vertex(select_texel(p, dFdx(vUv), dFdy(vUv), xi), wo, toLocal, view.ids, only);
#else
		value = shade_vertex(nearest_texel(p), wo, toLocal, view.ids, only);
#endif
		radiance += (w / total) * value;
	}
	return radiance;
}
#endif

void main() {
#if NUM_DIR_LIGHTS > 0
	for (int i = 0; i < NUM_DIR_LIGHTS; i++) {
		spmmLightShadow[i] = 1.0;
	}
#if defined(USE_SHADOWMAP) && NUM_DIR_LIGHT_SHADOWS > 0
	// three puts the lights that cast shadows first (WebGLLights).
	#pragma unroll_loop_start
	for ( int i = 0; i < NUM_DIR_LIGHT_SHADOWS; i ++ ) {
		spmmLightShadow[ i ] = receiveShadow ? getShadow( directionalShadowMap[ i ], directionalLightShadows[ i ].shadowMapSize, directionalLightShadows[ i ].shadowIntensity, directionalLightShadows[ i ].shadowBias, directionalLightShadows[ i ].shadowRadius, vDirectionalShadowCoord[ i ] ) : 1.0;
	}
	#pragma unroll_loop_end
#endif
#endif
	vec3 n = normalize(vWorldNormal);
	vec3 t = normalize(vWorldTangent.xyz - n * dot(n, vWorldTangent.xyz));
	vec3 b = cross(n, t) * vWorldTangent.w;
	mat3 toLocal = transpose(mat3(t, b, n)); // world -> material frame (x = u, y = v, z = normal)
	vec3 wo = toLocal * normalize(cameraPosition - vWorldPosition);
	vec2 uv = vUv;
#if SPMM_PARALLAX
	uv = parallax_uv(spmmHeight, vUv, wo, spmmHeightMax, spmmParallaxSteps, spmmParallaxRefinements);
#endif
	vec4 horizon[2] = vec4[2](vec4(0.0), vec4(0.0));
#if SPMM_SHADOWING
	// The level-0 texel under uv: level 0 lies at (0, 0) of the atlases, the horizon map's size.
	ivec2 p = nearest_texel(uv).xy;
	horizon[0] = texelFetch(spmmHorizon, ivec3(p, 0), 0);
	horizon[1] = texelFetch(spmmHorizon, ivec3(p, 1), 0);
#endif
#if SPMM_PARALLAX == 2
#if SPMM_FILTER == 1
	vec4 xi = spmm_random(uvec2(gl_FragCoord.xy), spmmSample);
#else
	vec4 xi = vec4(0.0);
#endif
	vec3 radiance = reprojected_shade(uv, wo, toLocal, xi);
#elif SPMM_FILTER == 2
	BilinearTexels around = bilinear_texels(uv);
	vec3 radiance = vec3(0.0);
	for (int k = 0; k < 4; k++) {
		if (around.weight[k] > 0.0) { // a texel centre, or a non-finite uv: fewer evaluations
			radiance += around.weight[k] * shade_texel(around.texel[k], wo, toLocal, horizon);
		}
	}
#elif SPMM_FILTER == 1
	vec4 xi = spmm_random(uvec2(gl_FragCoord.xy), spmmSample);
	vec3 radiance = shade_texel(select_texel(uv, dFdx(vUv), dFdy(vUv), xi), wo, toLocal, horizon);
#else
	vec3 radiance = shade_texel(nearest_texel(uv), wo, toLocal, horizon);
#endif
	gl_FragColor = vec4(radiance, 1.0);
	#include <tonemapping_fragment>
	#include <colorspace_fragment>
}
