import {
	DataTexture,
	GLSL3,
	HalfFloatType,
	NearestFilter,
	RedFormat,
	ShaderMaterial,
	WebGLRenderer,
} from "three";
import { probeShaderSource } from "./harness/probeShaders.js";
import { floatTexture, probeGrid, renderFloatPass } from "./harness/renderFloatPass.js";

// Parallax and horizon probe harness page (tests/e2e/parallax.test.js): the browser test calls
// window.runParallaxProbes(field, inputs, mode). The height field travels as the float16 bit
// patterns of tests/e2e/parallax_reference.py and is uploaded as the product packs it: one
// R16F texture, level 0 only, read with texelFetch.
const renderer = new WebGLRenderer({ canvas: document.getElementById("probe") });

/** The probe shader's modes (tests/e2e/shaders/parallax_probe.frag.glsl). */
const PROBE_MODES = Object.freeze({ parallax: 0, horizon: 1 });

function heightTexture(field) {
	const texture = new DataTexture(
		Uint16Array.from(field.bits),
		field.width,
		field.height,
		RedFormat,
		HalfFloatType,
	);
	texture.internalFormat = "R16F";
	texture.minFilter = texture.magFilter = NearestFilter;
	texture.generateMipmaps = false;
	texture.needsUpdate = true;
	return texture;
}

/**
 * @param {{bits: number[], width: number, height: number}} field - the height texture (mode
 *   horizon: any, unread)
 * @param {number[][]} inputs - per probe 12 floats, the three input texels of the probe shader
 * @param {"parallax"|"horizon"} mode
 * @returns {number[]} 4 floats a probe
 */
function runParallaxProbes(field, inputs, mode) {
	const n = inputs.length;
	const { width, height } = probeGrid(n);
	const data = new Float32Array(width * height * 12);
	for (const [i, values] of inputs.entries()) data.set(values, i * 12);
	const inputTexture = floatTexture(data, 3 * width, height);
	const heights = heightTexture(field);
	try {
		const pixels = renderFloatPass(
			renderer,
			new ShaderMaterial({
				glslVersion: GLSL3,
				vertexShader: probeShaderSource("probe.vert.glsl"),
				fragmentShader: probeShaderSource("parallax_probe.frag.glsl"),
				defines: { PROBE_MODE: PROBE_MODES[mode] },
				uniforms: { probeInputs: { value: inputTexture }, heightMap: { value: heights } },
			}),
			width,
			height,
		);
		return Array.from(pixels.subarray(0, n * 4));
	} finally {
		inputTexture.dispose();
		heights.dispose();
	}
}

window.runParallaxProbes = runParallaxProbes;
window.parallaxProbeReady = true;
