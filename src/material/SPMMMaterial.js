import { GLSL3, ShaderMaterial, UniformsLib, UniformsUtils, Vector2 } from "three";
import { MAX_ENVIRONMENT_LIGHTS, MAX_ENVIRONMENT_SHADOWS } from "./constants.js";
import { directionDefines } from "./directionTexture.js";
import { presetKnobs } from "./knobs.js";
import { shaderSource } from "./shaderLibrary.js";
import { spmmDefines } from "./spmmDefines.js";
import { levelUniforms, spmmUniforms } from "./spmmUniforms.js";

/**
 * A three.js ShaderMaterial (GLSL3) that renders a packed SPMM (Silva et al. 2012, section 3)
 * under the scene's DirectionalLights, any number of them (three compiles NUM_DIR_LIGHTS in).
 * Meshes need normals, uvs and tangents (the model's, or BufferGeometry.computeTangents()).
 *
 * Knobs (src/material/knobs.js) choose what the shader compiles; changing one recompiles it with
 * its defines (src/material/spmmDefines.js): `quality`, a preset of QUALITY_PRESETS ("full",
 * "balanced", "fast", "lobes"), sets them all; `setKnobs()` or the properties `maxLobes`
 * (1…packed), `residual` ("none" | "mean" | "lpca"), `lpcaComponents` (0…packed), `families`
 * (a subset of the packed ones), `filter` ("stochastic" | "nearest" | "bilinear") and `pyramid`
 * (true | false) change some, and for a material with relief (issue 14) `parallaxSteps` (0…64;
 * 0 compiles the march out, another count is a uniform) and `shadowing` (true | false). Edits are
 * uniforms: `tint`, `roughnessScale`, `residualStrength`.
 *
 * Relief (issue 14; manifest field relief): the fragment marches the view ray down the height
 * field to the surface point it shows (shaders/parallax.glsl) and every filter picks its texels
 * there; with shadowing each light is multiplied by the horizon map's visibility at that point
 * (shaders/horizon_visibility.glsl).
 *
 * Texture filtering (issue 13): with the stochastic filter (the default) every fragment reads
 * ONE texel, picked at random from its uv footprint with the filter's weights (bilinear up
 * close, trilinear and anisotropic over the material's prefiltered pyramid far away; Pharr et
 * al. 2024, shaders/texel_select.glsl); the mean over samples is the filtered shading. The
 * random numbers depend on the pixel and on `spmmSample`, this frame's sample index: pass one
 * `sampleUniform` ({value: 0}) to every material and set its value before each frame. `lodBias`
 * (levels, default 0) shifts the level of detail, for benchmarks.
 */
export class SPMMMaterial extends ShaderMaterial {
	/**
	 * @param {import("./SPMMLoader.js").SPMMAsset} asset
	 * @param {{uvScale?: Vector2, quality?: string, knobs?: object, sampleUniform?: {value: number},
	 *   environment?: {count: number, uniforms: object}}}
	 *   [options] - uvScale: repeats of the material sample per mesh uv unit; knobs: on top of the
	 *   preset; sampleUniform: the spmmSample uniform, shared (the material makes its own without);
	 *   environment: the environment's lights (setEnvironmentLights)
	 */
	constructor(
		asset,
		{
			uvScale = new Vector2(1, 1),
			quality = "full",
			knobs = {},
			sampleUniform = { value: 0 },
			environment = { count: 0, uniforms: {} },
		} = {},
	) {
		super({
			name: `SPMMMaterial(${asset.manifest.name})`,
			glslVersion: GLSL3,
			lights: true,
			vertexShader: shaderSource("spmm.vert.glsl"),
			fragmentShader: shaderSource("spmm.frag.glsl"),
			uniforms: UniformsUtils.merge([UniformsLib.lights, { spmmUvScale: { value: uvScale.clone() } }]),
		});
		// Textures are shared, not cloned by UniformsUtils.merge.
		// The sample uniform is assigned after the merge, which would clone it: it stays shared.
		Object.assign(this.uniforms, spmmUniforms(asset, { sampleUniform }));
		this.isSPMMMaterial = true;
		this.asset = asset;
		this._knobs = {};
		this.setEnvironmentLights(environment.count, environment.uniforms, {
			compile: false,
			shadows: environment.shadows ?? 0,
		});
		this.setQuality(quality, knobs);
	}

	/**
	 * The environment's directional lights (issue 15; src/viewer/EnvironmentLighting.js): `count`
	 * of them (0 … MAX_ENVIRONMENT_LIGHTS; a new count recompiles), read from `uniforms`, the
	 * {spmmEnvDirections, spmmEnvColors} objects the viewer shares with every material and updates
	 * before each sample. `shadows`: how many of the first lights are multiplied by a shadow map's
	 * visibility, that of three's directional light spmmEnvShadowOffset + i (the viewer's
	 * shadow-only lights; 0 … MAX_ENVIRONMENT_SHADOWS).
	 */
	setEnvironmentLights(count, uniforms = {}, { compile = true, shadows = 0 } = {}) {
		if (!Number.isInteger(count) || count < 0 || count > MAX_ENVIRONMENT_LIGHTS)
			throw new Error(`SPMMMaterial: ${count} environment lights; 0 to ${MAX_ENVIRONMENT_LIGHTS}`);
		if (!Number.isInteger(shadows) || shadows < 0 || shadows > Math.min(count, MAX_ENVIRONMENT_SHADOWS))
			throw new Error(
				`SPMMMaterial: ${shadows} environment shadows; 0 to ${Math.min(count, MAX_ENVIRONMENT_SHADOWS)}`,
			);
		const names = ["spmmEnvDirections", "spmmEnvColors", ...(shadows ? ["spmmEnvShadowOffset"] : [])];
		if (count > 0) {
			for (const name of names) {
				if (!uniforms[name]) throw new Error(`SPMMMaterial: environment lights without ${name}`);
				this.uniforms[name] = uniforms[name];
			}
		}
		this._environmentLights = count;
		this._environmentShadows = shadows;
		if (compile) this.setKnobs({});
		return this;
	}

	/** How many of the environment's lights the shader loops over. */
	get environmentLights() {
		return this._environmentLights;
	}

	/** The knobs in effect, clamped to what the material packs. */
	get knobs() {
		return spmmDefines(this.asset.manifest, this._knobs).knobs;
	}

	/** Sets every knob: the preset's, then `knobs` on top (any of maxLobes, residual, …). */
	setQuality(preset, knobs = {}) {
		try {
			this._knobs = presetKnobs(preset, knobs);
		} catch (error) {
			throw new Error(`SPMMMaterial: ${error.message}`);
		}
		this._quality = preset;
		return this.setKnobs({});
	}

	set quality(name) {
		this.setQuality(name);
	}

	/** The preset last set; knobs set since then may differ from it. */
	get quality() {
		return this._quality;
	}

	/**
	 * Sets any of maxLobes, residual, lpcaComponents, families, filter, pyramid, parallaxSteps,
	 * shadowing; recompiles when the defines change (the step count is a uniform: only 0 and back
	 * recompiles).
	 */
	setKnobs(knobs) {
		const merged = { ...this._knobs, ...knobs };
		const { light, view, manifest } = this.asset;
		const compiled = spmmDefines(manifest, merged); // throws on a bad knob, before any change
		this._knobs = merged;
		this.uniforms.spmmParallaxSteps.value = compiled.knobs.parallaxSteps;
		const defines = {
			...compiled.defines,
			SPMM_ENV_LIGHTS: this._environmentLights,
			SPMM_ENV_SHADOWS: this._environmentShadows,
			...directionDefines([light, view]),
		};
		if (JSON.stringify(defines) !== JSON.stringify(this.defines)) {
			// The level arrays hold exactly the SPMM_LEVELS the shader declares.
			for (const [name, { value }] of Object.entries(levelUniforms(manifest, defines.SPMM_LEVELS))) {
				this.uniforms[name].value = value;
			}
			this.defines = defines;
			this.needsUpdate = true;
		}
		return this;
	}

	get maxLobes() {
		return this.knobs.maxLobes;
	}
	set maxLobes(n) {
		this.setKnobs({ maxLobes: n });
	}
	get residual() {
		return this.knobs.residual;
	}
	set residual(mode) {
		this.setKnobs({ residual: mode });
	}
	get lpcaComponents() {
		return this.knobs.lpcaComponents;
	}
	set lpcaComponents(k) {
		this.setKnobs({ lpcaComponents: k });
	}
	get families() {
		return this.knobs.families;
	}
	/** Lobe families turned on (a subset of the packed ones); the others are compiled out. */
	set families(list) {
		this.setKnobs({ families: list });
	}
	get filter() {
		return this.knobs.filter;
	}
	/**
	 * "stochastic" (one texel a sample from the pixel's footprint), "nearest" (level 0) or
	 * "bilinear" (the four level-0 texels around the uv, each shaded, blended: 4× the cost).
	 */
	set filter(name) {
		this.setKnobs({ filter: name });
	}
	get pyramid() {
		return this.knobs.pyramid;
	}
	/** Whether the stochastic filter reads the prefiltered levels (false: level 0 alone). */
	set pyramid(on) {
		this.setKnobs({ pyramid: on });
	}
	get parallaxSteps() {
		return this.knobs.parallaxSteps;
	}
	/** Steps of the parallax march (0…64, issue 14); 0 compiles it out. 0 without relief. */
	set parallaxSteps(n) {
		this.setKnobs({ parallaxSteps: n });
	}
	get shadowing() {
		return this.knobs.shadowing;
	}
	/** Whether each light is multiplied by the horizon visibility (false without the horizon map). */
	set shadowing(on) {
		this.setKnobs({ shadowing: on });
	}

	// Edits: uniforms only, so the next frame shows them without a recompile.

	/** RGB multiplier of the whole material (a three.js Color, linear). */
	get tint() {
		return this.uniforms.spmmTint.value;
	}
	set tint(color) {
		this.uniforms.spmmTint.value.copy(color);
	}
	/** Scale on every lobe's roughness (shaders/edit_lobe_params.glsl); 1 leaves them as fitted. */
	get roughnessScale() {
		return this.uniforms.spmmRoughnessScale.value;
	}
	set roughnessScale(s) {
		if (!(s > 0)) throw new Error(`SPMMMaterial: roughnessScale ${s} must be positive`);
		this.uniforms.spmmRoughnessScale.value = s;
	}
	/** Multiplier of the residual (mean and LPCA terms); 0 shows the lobes alone. */
	get residualStrength() {
		return this.uniforms.spmmResidualStrength.value;
	}
	set residualStrength(k) {
		this.uniforms.spmmResidualStrength.value = k;
	}

	// Not knobs: the shared sample index, and a bias for benchmarks.

	/** The spmmSample uniform ({value}), shared where the constructor was given one. */
	get sampleUniform() {
		return this.uniforms.spmmSample;
	}
	/** Added to the stochastic filter's level of detail, in levels (default 0). */
	get lodBias() {
		return this.uniforms.spmmLodBias.value;
	}
	set lodBias(bias) {
		if (!Number.isFinite(bias)) throw new Error(`SPMMMaterial: lodBias ${bias} must be a finite number`);
		this.uniforms.spmmLodBias.value = bias;
	}
}
