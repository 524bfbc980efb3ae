import { GLSL3, ShaderMaterial } from "three";
import { directionDefines } from "../../../src/material/directionTexture.js";
import { spmmDefines } from "../../../src/material/spmmDefines.js";
import { spmmUniforms } from "../../../src/material/spmmUniforms.js";
import { probeShaderSource } from "./probeShaders.js";
import { floatTexture, probeGrid, renderFloatPass } from "./renderFloatPass.js";

/**
 * Evaluates shaders/evaluate_spmm.glsl at probes into a float render target, for comparison with
 * the numpy reference (`spmm eval`): the GPU half of every shader correctness test.
 *
 * @param {import("three").WebGLRenderer} renderer
 * @param {import("../../../src/material/SPMMLoader.js").SPMMAsset} asset
 * @param {{uv: number[], wi: number[], wo: number[]}[]} probes - local-frame directions
 * @param {object} [knobs] - quality knobs (src/material/spmmDefines.js) and live edits: tint [r, g, b],
 *   roughnessScale, residualStrength
 * @returns {Float32Array} RGB per probe
 */
export function renderProbes(renderer, asset, probes, knobs = {}) {
	const n = probes.length;
	const { width, height } = probeGrid(n);
	// Probe i's (uv, wi, wo) in texels (3·(i % width) + k, i / width) of a float texture.
	const inputs = new Float32Array(width * height * 3 * 4);
	probes.forEach((p, i) => {
		inputs.set([p.uv[0], p.uv[1], 0, 0, ...p.wi, 0, ...p.wo, 0], i * 12);
	});
	const inputTexture = floatTexture(inputs, 3 * width, height);
	const defines = spmmDefines(asset.manifest, knobs).defines;
	const material = new ShaderMaterial({
		glslVersion: GLSL3,
		vertexShader: probeShaderSource("probe.vert.glsl"),
		fragmentShader: probeShaderSource("probe.frag.glsl"),
		defines: { ...defines, ...directionDefines([asset.light, asset.view]), PROBE_COLUMNS: width },
		uniforms: {
			...spmmUniforms(asset, { levels: defines.SPMM_LEVELS }),
			probeInputs: { value: inputTexture },
		},
	});
	if (knobs.tint) material.uniforms.spmmTint.value.setRGB(...knobs.tint);
	if (knobs.roughnessScale !== undefined) material.uniforms.spmmRoughnessScale.value = knobs.roughnessScale;
	if (knobs.residualStrength !== undefined)
		material.uniforms.spmmResidualStrength.value = knobs.residualStrength;
	try {
		const pixels = renderFloatPass(renderer, material, width, height);
		const out = new Float32Array(n * 3);
		for (let i = 0; i < n; i++) out.set(pixels.subarray(i * 4, i * 4 + 3), i * 3);
		return out;
	} finally {
		inputTexture.dispose();
	}
}
