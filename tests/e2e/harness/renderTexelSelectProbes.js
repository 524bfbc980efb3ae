import { GLSL3, ShaderMaterial } from "three";
import { probeShaderSource } from "./probeShaders.js";
import { floatTexture, probeGrid, renderFloatPass } from "./renderFloatPass.js";

/** The probe shader's modes (tests/e2e/shaders/texel_select_probe.frag.glsl). */
export const PROBE_MODES = Object.freeze({ select: 0, bilinear: 1, random: 2 });

/**
 * Runs shaders/texel_select.glsl or shaders/random.glsl at probes into a float render target, for
 * comparison with spmm.core.texel_select and spmm.core.random (tests/e2e/texelSelect.test.js).
 *
 * @param {import("three").WebGLRenderer} renderer
 * @param {{levels: number[][], lodBias?: number}} pyramid - (x, y, width, height) per level,
 *   level 0 first (the shader's spmmLevelRect), and spmmLodBias
 * @param {number[][]} inputs - per probe 12 floats, the three input texels of the probe shader
 * @param {"select"|"bilinear"|"random"} mode
 * @returns {Float32Array} mode select: (x, y, level) per probe; bilinear: 4 × (x, y, level,
 *   weight) per probe, corner by corner; random: 4 numbers per probe
 */
export function renderTexelSelectProbes(renderer, pyramid, inputs, mode) {
	const n = inputs.length;
	const { width, height } = probeGrid(n);
	const data = new Float32Array(width * height * 12);
	for (const [i, values] of inputs.entries()) data.set(values, i * 12);
	const inputTexture = floatTexture(data, 3 * width, height);
	const levels = pyramid.levels.length;
	const pass = (corner) =>
		renderFloatPass(
			renderer,
			new ShaderMaterial({
				glslVersion: GLSL3,
				vertexShader: probeShaderSource("probe.vert.glsl"),
				fragmentShader: probeShaderSource("texel_select_probe.frag.glsl"),
				defines: { SPMM_LEVELS: levels, SPMM_RESIDUAL_MODE: 0, SPMM_LPCA: 0, PROBE_MODE: PROBE_MODES[mode] },
				uniforms: {
					probeInputs: { value: inputTexture },
					probeCorner: { value: corner },
					spmmLevelRect: { value: Int32Array.from(pyramid.levels.flat()) },
					spmmLevelResidual: { value: new Int32Array(2 * levels) },
					spmmLodBias: { value: pyramid.lodBias ?? 0 },
					spmmSample: { value: 0 },
				},
			}),
			width,
			height,
		);
	try {
		if (mode === "select") {
			const pixels = pass(0);
			const out = new Float32Array(n * 3);
			for (let i = 0; i < n; i++) out.set(pixels.subarray(i * 4, i * 4 + 3), i * 3);
			return out;
		}
		if (mode === "random") return pass(0).slice(0, n * 4);
		const out = new Float32Array(n * 16);
		for (let corner = 0; corner < 4; corner++) {
			const pixels = pass(corner);
			for (let i = 0; i < n; i++) out.set(pixels.subarray(i * 4, i * 4 + 4), i * 16 + corner * 4);
		}
		return out;
	} finally {
		inputTexture.dispose();
	}
}
