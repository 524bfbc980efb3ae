import {
	Color,
	DirectionalLight,
	Mesh,
	NeutralToneMapping,
	OrthographicCamera,
	Scene,
	SphereGeometry,
	SRGBColorSpace,
	Vector2,
	WebGLRenderer,
} from "three";
import { SPMMLoader } from "../../src/material/SPMMLoader.js";
import { SPMMMaterial } from "../../src/material/SPMMMaterial.js";
import { Accumulator } from "../../src/viewer/Accumulator.js";
import { jitter } from "../../src/viewer/jitter.js";

// Test scenes for the shader's screenshot goldens: one sphere per material in a row,
// under `lights` directional lights of different colours and directions. URL parameters:
// materials (comma-separated names under /materials/), lights, size, quality, samples (per
// pixel, default 16), filter (a knob: stochastic, nearest, bilinear). The picture is the
// converged mean of the samples, accumulated as the viewer does (src/viewer/Accumulator.js,
// jitter.js; issue 13: the goldens are converged renders).
const params = new URLSearchParams(location.search);
const names = (params.get("materials") ?? "demo-weave").split(",");
const lightCount = Number(params.get("lights") ?? 1);
const size = Number(params.get("size") ?? 256);
const quality = params.get("quality") ?? "full";
const samples = Number(params.get("samples") ?? 16);
const knobs = params.has("filter") ? { filter: params.get("filter") } : {};

const canvas = document.getElementById("scene");
const renderer = new WebGLRenderer({ canvas, antialias: false });
renderer.setSize(size, size, false);
renderer.outputColorSpace = SRGBColorSpace;
renderer.toneMapping = NeutralToneMapping;
const scene = new Scene();
scene.background = new Color(0x20242a);
const span = names.length;
const camera = new OrthographicCamera(-span, span, span, -span, 0.1, 100);
camera.position.set(0, 0, 10);
camera.lookAt(0, 0, 0);

const palette = [0xffffff, 0xff8866, 0x66aaff, 0x88ff88, 0xffdd55, 0xdd77ff, 0x55ffee, 0xff5599];
for (let i = 0; i < lightCount; i++) {
	const light = new DirectionalLight(palette[i % palette.length], (1.5 * Math.PI) / lightCount);
	const a = (2 * Math.PI * i) / lightCount + 0.4;
	light.position.set(3 * Math.cos(a), 3 * Math.sin(a), 2.5);
	scene.add(light, light.target);
}

const accumulator = new Accumulator(renderer);
accumulator.setSize(size, size);
const sampleUniform = { value: 0 }; // spmmSample of every material: the sample index

/** PNG bytes of the mean of `samples` fresh samples (rendered and read in one task). */
function render() {
	accumulator.reset();
	for (let i = 0; i < samples; i++) {
		sampleUniform.value = i;
		const [x, y] = jitter(i);
		if (i > 0) camera.setViewOffset(size, size, x, y, size, size);
		accumulator.add(scene, camera);
		camera.clearViewOffset();
	}
	accumulator.display(scene.background);
	const url = canvas.toDataURL("image/png");
	return Uint8Array.from(atob(url.slice(url.indexOf(",") + 1)), (c) => c.charCodeAt(0));
}

try {
	const assets = await Promise.all(
		names.map((name) => new SPMMLoader().loadAsync(`/materials/${encodeURIComponent(name)}/manifest.json`)),
	);
	const geometry = new SphereGeometry(0.95, 96, 64);
	geometry.computeTangents();
	assets.forEach((asset, i) => {
		const material = new SPMMMaterial(asset, { uvScale: new Vector2(6, 3), quality, knobs, sampleUniform });
		const mesh = new Mesh(geometry, material);
		mesh.position.x = 2 * i - (span - 1);
		mesh.rotation.x = 0.5;
		scene.add(mesh);
	});
	window.spmmViewer = { screenshot: render };
	render();
	document.body.dataset.state = "ready";
} catch (error) {
	document.getElementById("error").textContent = error.message;
	document.body.dataset.state = "error";
	console.error(error);
}
