import {
	DirectionalLight,
	FloatType,
	Mesh,
	NearestFilter,
	OrthographicCamera,
	PlaneGeometry,
	RGBAFormat,
	Scene,
	Vector3,
	WebGLRenderer,
	WebGLRenderTarget,
} from "three";
import { SPMMLoader } from "../../src/material/SPMMLoader.js";
import { SPMMMaterial } from "../../src/material/SPMMMaterial.js";

// Environment lights probe page (tests/e2e/environmentLights.test.js): window.runEnvironmentLights
// renders the real SPMMMaterial (nearest filter, one sample) on a unit plane z = 0 (uv 0…1 across
// it, tangent +x) that fills an orthographic SIZE × SIZE float target, seen from (0, 0, CAMERA_Z),
// under environment lights (SPMM_ENV_LIGHTS, the shared uniforms) and three directional lights
// (each {direction, color}), and returns the pixels, rows from the bottom.
export const SIZE = 32;
export const CAMERA_Z = 2;
const renderer = new WebGLRenderer({ canvas: document.getElementById("probe") });
const assets = new Map();

async function runEnvironmentLights(url, { environment = [], directional = [] }) {
	if (!assets.has(url)) assets.set(url, await new SPMMLoader().loadAsync(url));
	const uniforms = {
		spmmEnvDirections: { value: environment.map((l) => new Vector3(...l.direction).normalize()) },
		spmmEnvColors: { value: environment.map((l) => new Vector3(...l.color)) },
		spmmEnvShadowOffset: { value: 0 },
	};
	const material = new SPMMMaterial(assets.get(url), {
		knobs: { filter: "nearest" },
		environment: { count: environment.length, uniforms },
	});
	const geometry = new PlaneGeometry(1, 1);
	geometry.computeTangents();
	const scene = new Scene();
	scene.add(new Mesh(geometry, material));
	for (const l of directional) {
		const light = new DirectionalLight(0xffffff, 1); // target at the origin: direction = position
		light.color.setRGB(...l.color);
		light.position.fromArray(l.direction);
		scene.add(light);
	}
	const camera = new OrthographicCamera(-0.5, 0.5, 0.5, -0.5, 0.1, 10);
	camera.position.set(0, 0, CAMERA_Z);
	const target = new WebGLRenderTarget(SIZE, SIZE, {
		type: FloatType,
		format: RGBAFormat,
		minFilter: NearestFilter,
		magFilter: NearestFilter,
	});
	try {
		renderer.setRenderTarget(target);
		renderer.setClearColor(0x000000, 0);
		renderer.clear();
		renderer.render(scene, camera);
		const pixels = new Float32Array(SIZE * SIZE * 4);
		renderer.readRenderTargetPixels(target, 0, 0, SIZE, SIZE, pixels);
		return { pixels: Array.from(pixels), defines: { ...material.defines } };
	} finally {
		renderer.setRenderTarget(null);
		target.dispose();
		geometry.dispose();
		material.dispose();
	}
}

window.runEnvironmentLights = runEnvironmentLights;
window.environmentLightsProbeReady = true;
