import {
	FloatType,
	LinearSRGBColorSpace,
	NoToneMapping,
	PerspectiveCamera,
	PMREMGenerator,
	Scene,
	WebGLRenderer,
	WebGLRenderTarget,
} from "three";
import { environmentTexture } from "../../src/environment/environmentTexture.js";
import { parseEnvironment, prepareEnvironment } from "../../src/environment/parseEnvironment.js";

// Environment probe harness page (issue 15): the browser tests call
// window.lookAround(base64, name, directions, via), which parses the file, makes its texture,
// shows it as scene.background (directly, or through its PMREM) and returns the mean linear RGB
// seen by a 2° camera looking along each direction.
const SIZE = 8;
const renderer = new WebGLRenderer({ canvas: document.getElementById("probe") });
renderer.outputColorSpace = LinearSRGBColorSpace;
renderer.toneMapping = NoToneMapping;
const target = new WebGLRenderTarget(SIZE, SIZE, { type: FloatType });
const pixels = new Float32Array(SIZE * SIZE * 4);

window.lookAround = async (base64, name, directions, via) => {
	const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
	await prepareEnvironment(bytes);
	const map = parseEnvironment(bytes, name);
	const texture = environmentTexture(map);
	const scene = new Scene();
	let pmrem = null;
	if (via === "pmrem") {
		const generator = new PMREMGenerator(renderer);
		pmrem = generator.fromEquirectangular(texture);
		generator.dispose();
		scene.background = pmrem.texture;
	} else {
		scene.background = texture;
	}
	const camera = new PerspectiveCamera(2, 1, 0.01, 10);
	const seen = directions.map(([x, y, z]) => {
		camera.up.set(...(Math.abs(y) > 0.9 ? [0, 0, 1] : [0, 1, 0]));
		camera.lookAt(x, y, z);
		renderer.setRenderTarget(target);
		renderer.render(scene, camera);
		renderer.readRenderTargetPixels(target, 0, 0, SIZE, SIZE, pixels);
		const mean = [0, 0, 0];
		for (let i = 0; i < SIZE * SIZE; i++)
			for (let k = 0; k < 3; k++) mean[k] += pixels[i * 4 + k] / (SIZE * SIZE);
		return mean;
	});
	renderer.setRenderTarget(null);
	texture.dispose();
	pmrem?.dispose();
	return seen;
};
window.environmentProbeReady = true;
