import {
	BufferAttribute,
	BufferGeometry,
	DirectionalLight,
	FloatType,
	GLSL3,
	Mesh,
	NearestFilter,
	PerspectiveCamera,
	RGBAFormat,
	Scene,
	ShaderMaterial,
	Vector2,
	WebGLRenderer,
	WebGLRenderTarget,
} from "three";
import { SPMMLoader } from "../../src/material/SPMMLoader.js";
import { SPMMMaterial } from "../../src/material/SPMMMaterial.js";
import { shaderSource } from "../../src/material/shaderLibrary.js";
import { probeShaderSource } from "./harness/probeShaders.js";

// Relief probe page (tests/e2e/relief.test.js): window.runRelief(url, cases, knobs) renders each
// case of tests/e2e/relief_reference.py with the real SPMMMaterial (spmm.vert.glsl and
// spmm.frag.glsl's main) into an RGBA32F target and returns its pixels; window.runReliefInputs
// renders the same meshes with tests/e2e/shaders/relief_inputs.frag.glsl, what main sees (uv,
// wo), to measure how closely the geometry recovers it.
const renderer = new WebGLRenderer({ canvas: document.getElementById("probe") });

/** The case's plane z = 0: one vertex a pixel corner, normal +z, tangent +x (x = u, y = v). */
function planeMesh(c, material) {
	const columns = c.width + 1;
	const count = columns * (c.height + 1);
	const geometry = new BufferGeometry();
	geometry.setAttribute("position", new BufferAttribute(Float32Array.from(c.positions), 3));
	geometry.setAttribute("uv", new BufferAttribute(Float32Array.from(c.uvs), 2));
	const normal = new Float32Array(count * 3);
	const tangent = new Float32Array(count * 4);
	for (let i = 0; i < count; i++) {
		normal[i * 3 + 2] = 1;
		tangent[i * 4] = 1;
		tangent[i * 4 + 3] = 1;
	}
	geometry.setAttribute("normal", new BufferAttribute(normal, 3));
	geometry.setAttribute("tangent", new BufferAttribute(tangent, 4));
	const index = [];
	for (let j = 0; j < c.height; j++) {
		for (let i = 0; i < c.width; i++) {
			const a = j * columns + i;
			index.push(a, a + 1, a + columns + 1, a, a + columns + 1, a + columns);
		}
	}
	geometry.setIndex(index);
	const mesh = new Mesh(geometry, material);
	mesh.frustumCulled = false;
	return mesh;
}

/** The case's camera, its matrices as given (three does not recompute them). */
function caseCamera(c) {
	const camera = new PerspectiveCamera();
	camera.matrixAutoUpdate = false;
	camera.matrixWorldAutoUpdate = false;
	camera.matrixWorld.fromArray(c.matrixWorld);
	camera.matrixWorldInverse.copy(camera.matrixWorld).invert();
	camera.projectionMatrix.fromArray(c.projection);
	camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
	return camera;
}

/** RGBA per pixel, rows from the bottom: `material` on the case's plane under its light. */
function renderCase(c, material) {
	const scene = new Scene();
	const mesh = planeMesh(c, material);
	scene.add(mesh);
	const light = new DirectionalLight(0xffffff, 1); // target at the origin: direction = position
	light.position.fromArray(c.light);
	scene.add(light);
	const target = new WebGLRenderTarget(c.width, c.height, {
		type: FloatType,
		format: RGBAFormat,
		minFilter: NearestFilter,
		magFilter: NearestFilter,
		depthBuffer: false,
	});
	try {
		renderer.setRenderTarget(target);
		renderer.setClearColor(0x000000, 0);
		renderer.clear();
		renderer.render(scene, caseCamera(c));
		const pixels = new Float32Array(c.width * c.height * 4);
		renderer.readRenderTargetPixels(target, 0, 0, c.width, c.height, pixels);
		return Array.from(pixels);
	} finally {
		renderer.setRenderTarget(null);
		target.dispose();
		mesh.geometry.dispose();
	}
}

const assets = new Map();

/**
 * @param {string} url - the packed material's manifest
 * @param {object[]} cases - relief_reference.py's cases (no per-pixel fields needed)
 * @param {object} knobs - SPMMMaterial knobs (filter, parallaxSteps, shadowing, …)
 * @returns {Promise<{pixels: number[][], knobs: object, defines: object}>}
 */
async function runRelief(url, cases, knobs) {
	if (!assets.has(url)) assets.set(url, await new SPMMLoader().loadAsync(url));
	const material = new SPMMMaterial(assets.get(url), { knobs });
	try {
		const pixels = cases.map((c) => renderCase(c, material));
		return { pixels, knobs: material.knobs, defines: { ...material.defines } };
	} finally {
		material.dispose();
	}
}

/** Per case {uv: [u, v] per pixel, wo: [x, y, z] per pixel}, as main computes them. */
function runReliefInputs(cases) {
	const pass = (output) =>
		new ShaderMaterial({
			glslVersion: GLSL3,
			vertexShader: shaderSource("spmm.vert.glsl"),
			fragmentShader: probeShaderSource("relief_inputs.frag.glsl"),
			defines: { RELIEF_OUTPUT: output },
			uniforms: { spmmUvScale: { value: new Vector2(1, 1) } },
		});
	return cases.map((c) => {
		const [uv, wo] = [0, 1].map((output) => {
			const material = pass(output);
			try {
				return renderCase(c, material);
			} finally {
				material.dispose();
			}
		});
		const n = c.width * c.height;
		return {
			uv: Array.from({ length: n }, (_, i) => [uv[i * 4], uv[i * 4 + 1]]),
			wo: Array.from({ length: n }, (_, i) => [wo[i * 4], wo[i * 4 + 1], wo[i * 4 + 2]]),
		};
	});
}

window.runRelief = runRelief;
window.runReliefInputs = runReliefInputs;
window.reliefProbeReady = true;
