import { Euler, PMREMGenerator, Vector3 } from "three";
import { environmentSampler } from "../environment/environmentSampler.js";
import { environmentTexture } from "../environment/environmentTexture.js";
import { medianCut } from "../environment/medianCut.js";
import { DEFAULT_ENVIRONMENT_LIGHTS, MAX_ENVIRONMENT_LIGHTS } from "../material/constants.js";

/** How the SPMMs sample the environment (docs/environment.md, "SPMMs under the environment"). */
export const ENVIRONMENT_SAMPLING = Object.freeze(["accumulate", "median-cut"]);

/**
 * An HDR environment (issue 15) in the two forms the viewer lights with:
 *
 * - for three's standard materials, its PMREM (prefiltered, mipmapped radiance: scene.environment);
 * - for SPMMs, `count` directional lights through their shader's light loop
 *   (shaders/spmm.frag.glsl, SPMM_ENV_LIGHTS). Sample 0 of an accumulation (and every interactive
 *   frame) takes the median cut's lights (Debevec 2005): each region's exact integral at its
 *   centroid. With sampling "accumulate", every later sample takes fresh importance-sampled
 *   directions, one in each region (stratified), whose estimator is unbiased: the mean of samples
 *   1 … n converges to the environment integral of the SPMM, and sample 0's share of the mean
 *   carries the median cut's bias, 1/n of it (measured: docs/environment.md).
 *
 * Directions are world space: the map's own frame (three's equirectUv, src/environment/medianCut.js)
 * turned by the rotation about +y, as three turns scene.environment and scene.background by
 * environmentRotation and backgroundRotation. Colours are times the intensity.
 */
export class EnvironmentLighting {
	/** @param {import("three").WebGLRenderer} renderer */
	constructor(renderer) {
		this.renderer = renderer;
		this.map = null; // {width, height, data}: the parsed map, rows from the top
		this.texture = null; // the equirectangular DataTexture (background, PMREM's source)
		this.pmrem = null; // the PMREM render target
		this.count = DEFAULT_ENVIRONMENT_LIGHTS;
		this.intensity = 1;
		this.rotationDeg = 0;
		this.sampling = "accumulate";
		this.lights = []; // the median cut's, in the map's frame
		this.sampler = null;
		this.uniforms = {
			spmmEnvDirections: { value: [] },
			spmmEnvColors: { value: [] },
			// three's index of the first shadow-only light (the key lights that cast shadows come first).
			spmmEnvShadowOffset: { value: 0 },
		};
		this.timings = {}; // milliseconds of the last preprocessing: medianCutMs, samplerMs, pmremMs
		this.sample = -1; // the sample index the uniforms hold
		/**
		 * Added to the index of the importance-sampled lights (samples ≥ 1): 0 in the viewer; a
		 * benchmark renders independent estimates with different offsets.
		 */
		this.sampleOffset = 0;
		this.offsetInUniforms = 0;
	}

	/** Replaces the map (a parsed one: src/environment/parseEnvironment.js) and prepares it. */
	setMap(map) {
		const texture = environmentTexture(map);
		const start = performance.now();
		const pmrem = this.#pmremOf(texture);
		this.timings.pmremMs = performance.now() - start;
		this.#disposeTextures();
		this.map = map;
		this.texture = texture;
		this.pmrem = pmrem;
		this.#cut();
		const { pmremMs, medianCutMs, samplerMs } = this.timings;
		this.timings.preprocessMs = pmremMs + medianCutMs + samplerMs;
		return this;
	}

	/**
	 * Renders the PMREM again from the map's texture: after a lost WebGL context is restored, its
	 * render target is there again but empty (three re-uploads the DataTexture by itself).
	 */
	restorePmrem() {
		if (!this.texture) return;
		const pmrem = this.#pmremOf(this.texture);
		this.pmrem?.dispose();
		this.pmrem = pmrem;
	}

	/** three's PMREM render target of an equirectangular texture (for standard materials). */
	#pmremOf(texture) {
		const generator = new PMREMGenerator(this.renderer);
		try {
			return generator.fromEquirectangular(texture);
		} finally {
			generator.dispose();
		}
	}

	/** The number of lights (1 … MAX_ENVIRONMENT_LIGHTS): a new median cut. */
	setCount(count) {
		if (!Number.isInteger(count) || count < 1 || count > MAX_ENVIRONMENT_LIGHTS)
			throw new Error(
				`environment: lights ${count} is not a whole number from 1 to ${MAX_ENVIRONMENT_LIGHTS}`,
			);
		if (count === this.count) return this;
		this.count = count;
		if (this.map) this.#cut();
		return this;
	}

	setSampling(sampling) {
		if (!ENVIRONMENT_SAMPLING.includes(sampling))
			throw new Error(`environment: sampling ${sampling} is not one of ${ENVIRONMENT_SAMPLING.join(", ")}`);
		this.sampling = sampling;
		this.sample = -1;
		return this;
	}

	setIntensity(intensity) {
		this.intensity = intensity;
		this.sample = -1;
		return this;
	}

	setRotation(degrees) {
		this.rotationDeg = degrees;
		this.sample = -1;
		return this;
	}

	/** The rotation as three's Euler (scene.environmentRotation, backgroundRotation). */
	get euler() {
		return new Euler(0, (this.rotationDeg * Math.PI) / 180, 0);
	}

	#cut() {
		let start = performance.now();
		this.lights = medianCut(this.map, this.count);
		this.timings.medianCutMs = performance.now() - start;
		start = performance.now();
		this.sampler = environmentSampler(this.map, this.lights);
		this.timings.samplerMs = performance.now() - start;
		const values = () => Array.from({ length: this.count }, () => new Vector3());
		this.uniforms.spmmEnvDirections.value = values();
		this.uniforms.spmmEnvColors.value = values();
		this.sample = -1;
	}

	/**
	 * The lights of accumulation sample `index` (world space, times the intensity): the median
	 * cut's for sample 0 and with sampling "median-cut", else importance-sampled ones.
	 */
	lightsFor(index) {
		const lights =
			index === 0 || this.sampling === "median-cut"
				? this.lights
				: this.sampler.sampleLights(index + this.sampleOffset);
		const turn = this.euler;
		return lights.map((l) => ({
			direction: new Vector3(...l.direction).applyEuler(turn).normalize(),
			color: new Vector3(...l.color).multiplyScalar(this.intensity),
		}));
	}

	/** Puts the lights of sample `index` in the shared uniforms (before that sample renders). */
	setSample(index) {
		if (!this.map) return;
		const key = this.sampling === "median-cut" ? 0 : index;
		if (key === this.sample && this.offsetInUniforms === this.sampleOffset) return;
		this.offsetInUniforms = this.sampleOffset;
		const lights = this.lightsFor(key);
		lights.forEach((l, i) => {
			this.uniforms.spmmEnvDirections.value[i].copy(l.direction);
			this.uniforms.spmmEnvColors.value[i].copy(l.color);
		});
		this.sample = key;
	}

	#disposeTextures() {
		this.texture?.dispose();
		this.pmrem?.dispose();
		this.texture = null;
		this.pmrem = null;
	}

	dispose() {
		this.#disposeTextures();
		this.map = null;
	}
}
