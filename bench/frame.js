import {
	AdditiveBlending,
	Box3,
	Color,
	DataTexture,
	DirectionalLight,
	FloatType,
	LinearMipmapLinearFilter,
	Mesh,
	MeshPhysicalMaterial,
	NearestFilter,
	NeutralToneMapping,
	PerspectiveCamera,
	RepeatWrapping,
	RGBAFormat,
	Scene,
	ShaderMaterial,
	Sphere,
	SphereGeometry,
	SRGBColorSpace,
	Vector2,
	Vector3,
	WebGLRenderer,
	WebGLRenderTarget,
} from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { SPMMLoader } from "../src/material/SPMMLoader.js";
import { SPMMMaterial } from "../src/material/SPMMMaterial.js";
import { BTFMaterial, loadBTF } from "./BTFMaterial.js";
import { DepthPrepass } from "./DepthPrepass.js";
import { FrameTimer } from "./frameTimer.js";

// Frame-time harness of `npm run bench` (bench/bench.mjs drives it): a sphere in a
// square canvas under n directional lights, scaled for the share of the target it covers (at
// scale 1 it touches the frame: about 78 %), tessellated at will, split into latitude bands of
// about equal screen area that each take one of several SPMMMaterials, or one
// MeshPhysicalMaterial (what a web developer would use instead), or the raw BTF
// (bench/BTFMaterial.js). Frames are timed with the GPU timer query where the context has one
// (bench/frameTimer.js) and always with wall time around a synchronising readPixels; images for
// the accuracy study are rendered into float targets (linear, no tone mapping).
const canvas = document.getElementById("bench");
const renderer = new WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: false });
renderer.outputColorSpace = SRGBColorSpace;
renderer.toneMapping = NeutralToneMapping;
const gl = renderer.getContext();
const assets = new Map();
const btfs = new Map();
const models = new Map();
const prepass = new DepthPrepass();
let reference = null; // the float image that benchImage compares with

const cached = (map, key, load) => {
	if (!map.has(key)) map.set(key, load(key));
	return map.get(key);
};

function lights(n) {
	const out = [];
	for (let i = 0; i < n; i++) {
		const light = new DirectionalLight(0xffffff, Math.PI / n);
		const a = (2 * Math.PI * i) / Math.max(n, 1);
		light.position.set(2 * Math.cos(a), 2.5, 2 * Math.sin(a) + 2);
		out.push(light, light.target);
	}
	return out;
}

function physical() {
	return new MeshPhysicalMaterial({
		color: new Color(0.55, 0.3, 0.2),
		roughness: 0.7,
		sheen: 1,
		sheenRoughness: 0.5,
		sheenColor: new Color(0.8, 0.7, 0.6),
	});
}

/**
 * A size × size RGBA8 texture of a procedural twill (the bench's stand-in for a textile's
 * texture set), repeated (8, 4) times over the sphere like the SPMM's uvScale, with mipmaps and
 * trilinear filtering, as a web developer's texture set would be; `value(u, v, i, j)` gives RGBA
 * in 0…1 for thread (i, j) of an 8 × 8 weave at texel (u, v).
 */
function weaveTexture(size, value, srgb) {
	const data = new Uint8Array(size * size * 4);
	for (let y = 0; y < size; y++)
		for (let x = 0; x < size; x++) {
			const u = (x + 0.5) / size;
			const v = (y + 0.5) / size;
			const rgba = value(u, v, Math.floor(8 * u), Math.floor(8 * v));
			for (let c = 0; c < 4; c++)
				data[4 * (y * size + x) + c] = Math.round(255 * Math.min(1, Math.max(0, rgba[c])));
		}
	const texture = new DataTexture(data, size, size, RGBAFormat);
	texture.wrapS = texture.wrapT = RepeatWrapping;
	texture.repeat.set(8, 4);
	texture.generateMipmaps = true;
	texture.minFilter = LinearMipmapLinearFilter;
	if (srgb) texture.colorSpace = SRGBColorSpace;
	texture.needsUpdate = true;
	return texture;
}

/**
 * MeshPhysicalMaterial with a full texture set at the SPMM's texel density (issue 18): base
 * colour, normal, roughness, sheen colour and sheen roughness maps of `size`² texels (the main
 * material's level 0), repeated like the SPMM.
 */
function texturedPhysical(size) {
	const warp = (i, j) => (i + j) % 4 < 2; // a 2/2 twill: which thread is on top
	const height = (u, v, i, j) =>
		warp(i, j) ? Math.sin(Math.PI * ((8 * v) % 1)) : Math.sin(Math.PI * ((8 * u) % 1));
	const map = weaveTexture(
		size,
		(_u, _v, i, j) => (warp(i, j) ? [0.45, 0.25, 0.18, 1] : [0.6, 0.38, 0.26, 1]),
		true,
	);
	const normalMap = weaveTexture(size, (u, v, i, j) => {
		const e = 1 / size;
		const dx = (height(u + e, v, i, j) - height(u - e, v, i, j)) / 2;
		const dy = (height(u, v + e, i, j) - height(u, v - e, i, j)) / 2;
		return [0.5 - dx, 0.5 - dy, 1, 1];
	});
	// roughness in G (three reads roughnessMap.g), sheen roughness in A (sheenRoughnessMap.a)
	const roughnessMap = weaveTexture(size, (_u, _v, i, j) => [
		1,
		warp(i, j) ? 0.65 : 0.8,
		1,
		warp(i, j) ? 0.4 : 0.6,
	]);
	const sheenColorMap = weaveTexture(
		size,
		(_u, _v, i, j) => (warp(i, j) ? [0.8, 0.7, 0.6, 1] : [0.7, 0.6, 0.5, 1]),
		true,
	);
	const material = new MeshPhysicalMaterial({
		color: 0xffffff,
		map,
		normalMap,
		roughness: 1,
		roughnessMap,
		sheen: 1,
		sheenRoughness: 1,
		sheenRoughnessMap: roughnessMap,
		sheenColor: 0xffffff,
		sheenColorMap,
	});
	const textures = [map, normalMap, roughnessMap, sheenColorMap];
	const dispose = material.dispose.bind(material);
	material.dispose = () => {
		for (const t of textures) t.dispose();
		dispose();
	};
	return material;
}

/** Share of a unit disk above height y (the sphere seen from far away). */
const diskShareAbove = (y) => (Math.acos(y) - y * Math.sqrt(1 - y * y)) / Math.PI;

/**
 * A tessellated unit sphere whose index is split into `bands` groups of whole rows, cut where
 * each band covers about the same share of the disk the camera sees.
 */
function sphere([widthSegments, heightSegments], bands) {
	const geometry = new SphereGeometry(1, widthSegments, heightSegments);
	geometry.computeTangents();
	geometry.clearGroups();
	// SphereGeometry's index: row 0 and the last row hold one triangle a segment, the others two.
	const rowStart = (row) => (row === 0 ? 0 : 3 * widthSegments + (row - 1) * 6 * widthSegments);
	const total = geometry.index.count;
	let start = 0;
	for (let k = 1; k <= bands; k++) {
		let row = heightSegments;
		if (k < bands) {
			let lo = -1;
			let hi = 1; // bisect for the height y above which k/bands of the disk lies
			for (let i = 0; i < 50; i++) {
				const mid = (lo + hi) / 2;
				if (diskShareAbove(mid) > k / bands) lo = mid;
				else hi = mid;
			}
			row = Math.min(heightSegments - 1, Math.max(1, Math.round((Math.acos(lo) / Math.PI) * heightSegments)));
		}
		const end = k === bands ? total : rowStart(row);
		geometry.addGroup(start, end - start, k - 1);
		start = end;
	}
	return geometry;
}

async function spmmMaterial(url, config) {
	const asset = await cached(assets, url, (u) => new SPMMLoader().loadAsync(u));
	const material = new SPMMMaterial(asset, { uvScale: new Vector2(8, 4) });
	const { quality, ...knobs } = config.knobs ?? {};
	if (quality) material.quality = quality;
	material.setKnobs(knobs);
	if (config.defines) {
		material.defines = { ...material.defines, ...config.defines };
		material.needsUpdate = true;
	}
	if (config.toneMapped === false) material.toneMapped = false;
	if (config.lookup !== undefined) {
		material.defines = { ...material.defines, SPMM_TRIANGLE_LOOKUP: config.lookup };
		material.needsUpdate = true;
	}
	return material;
}

/**
 * @typedef {{materials: string[], mode: "spmm"|"physical"|"physical-textured"|"btf", btf?: string,
 *   knobs?: object, lookup?: number, defines?: object, toneMapped?: boolean, textureSize?: number, lights: number, size: number, scale?: number, segments?: number[],
 *   bands?: number}} SceneConfig
 */

/**
 * A glTF model (the demo's shoe, issue 18's depth pre-pass study) with one SPMM a mesh, the
 * config's materials in turn, seen from direction config.view (default front-right-above).
 */
async function buildModelScene(config) {
	const gltf = await cached(models, config.model, (url) => new GLTFLoader().loadAsync(url));
	const root = gltf.scene.clone(true);
	const materials = [];
	let k = 0;
	const meshes = [];
	root.traverse((o) => {
		if (o.isMesh) meshes.push(o);
	});
	for (const mesh of meshes) {
		const material = await spmmMaterial(config.materials[k++ % config.materials.length], config);
		mesh.material = material;
		materials.push(material);
	}
	const scene = new Scene();
	scene.add(root, ...lights(config.lights));
	const sphere = new Box3().setFromObject(root).getBoundingSphere(new Sphere());
	const camera = new PerspectiveCamera(30, 1, sphere.radius / 20, sphere.radius * 20);
	// 0.7 of the distance at which the bounding sphere touches the frame: a long shoe's sphere is
	// much larger than its silhouette.
	const distance = (0.7 * sphere.radius) / Math.sin((15 * Math.PI) / 180);
	const view = new Vector3(...(config.view ?? [0.6, 0.45, 0.66])).normalize();
	camera.position.copy(sphere.center).addScaledVector(view, distance);
	camera.lookAt(sphere.center);
	const triangles = meshes.reduce(
		(n, m) => n + (m.geometry.index?.count ?? m.geometry.attributes.position.count) / 3,
		0,
	);
	return {
		scene,
		camera,
		dispose: () => {
			for (const m of materials) m.dispose();
		},
		triangles,
	};
}

/** Renders a built scene: with the depth pre-pass when its config asks for it. */
function draw(built) {
	if (built.prepass) prepass.renderScene(renderer, built.scene, built.camera);
	else renderer.render(built.scene, built.camera);
}

/**
 * Fragments shaded per covered pixel in the draw order of `built` (with the depth test, as the
 * SPMM pass runs): every fragment that passes adds 1 to a float target.
 */
function overdraw(built, size) {
	const target = new WebGLRenderTarget(size, size, { type: FloatType, format: RGBAFormat });
	const counter = new ShaderMaterial({
		vertexShader: "void main() { gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0); }",
		fragmentShader: "void main() { gl_FragColor = vec4(1.0); }",
		blending: AdditiveBlending,
		depthTest: true,
		depthWrite: true,
	});
	const override = built.scene.overrideMaterial;
	try {
		built.scene.overrideMaterial = counter;
		renderer.setRenderTarget(target);
		renderer.setClearColor(0x000000, 0);
		draw(built); // the pre-pass keeps its own material and restores the counter after it
		const pixels = new Float32Array(size * size * 4);
		renderer.readRenderTargetPixels(target, 0, 0, size, size, pixels);
		let shaded = 0;
		let covered = 0;
		for (let i = 0; i < pixels.length; i += 4) {
			shaded += pixels[i];
			if (pixels[i] > 0) covered++;
		}
		return shaded / Math.max(covered, 1);
	} finally {
		built.scene.overrideMaterial = override;
		renderer.setRenderTarget(null);
		target.dispose();
		counter.dispose();
	}
}

/** @param {SceneConfig} config */
async function buildScene(config) {
	if (config.model) return { ...(await buildModelScene(config)), prepass: Boolean(config.prepass) };
	const scene = new Scene();
	const camera = new PerspectiveCamera(30, 1, 0.1, 100);
	camera.position.set(0, 0, 1 / Math.sin((15 * Math.PI) / 180)); // the unit sphere touches the frame
	camera.lookAt(0, 0, 0);
	scene.add(...lights(config.lights));
	const bands = config.bands ?? 1;
	const geometry = sphere(config.segments ?? [128, 96], bands);
	let materials;
	if (config.mode === "physical") {
		materials = [physical()];
	} else if (config.mode === "physical-textured") {
		materials = [texturedPhysical(config.textureSize ?? 32)];
	} else if (config.mode === "btf") {
		const asset = await cached(assets, config.materials[0], (u) => new SPMMLoader().loadAsync(u));
		const btf = await cached(btfs, config.btf, loadBTF);
		materials = [new BTFMaterial(btf, asset, { uvScale: new Vector2(8, 4) })];
	} else {
		materials = [];
		for (let k = 0; k < bands; k++)
			materials.push(await spmmMaterial(config.materials[k % config.materials.length], config));
	}
	const mesh = new Mesh(geometry, bands > 1 ? materials : materials[0]);
	if (bands === 1) geometry.clearGroups();
	mesh.scale.setScalar(config.scale ?? 1);
	scene.add(mesh);
	const dispose = () => {
		for (const m of materials) m.dispose();
		geometry.dispose();
	};
	return { scene, camera, dispose, triangles: geometry.index.count / 3 };
}

function coverage(size) {
	const pixels = new Uint8Array(size * size * 4);
	gl.readPixels(0, 0, size, size, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
	let covered = 0;
	for (let i = 3; i < pixels.length; i += 4) if (pixels[i] > 0) covered++;
	return covered / (size * size);
}

const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));
const prepared = new Map();

/**
 * Builds a scene and renders `warmup` frames (which compile and upload), keeping it for
 * benchFrames, so that a run can interleave its configurations round after round.
 *
 * @param {string} id
 * @param {SceneConfig & {warmup: number}} config
 * @returns {Promise<{coverage: number, triangles: number}>}
 */
window.benchPrepare = async (id, config) => {
	renderer.setSize(config.size, config.size, false);
	renderer.setClearColor(0x000000, 0);
	const built = await buildScene(config);
	const pixel = new Uint8Array(4);
	for (let i = 0; i < Math.max(1, config.warmup); i++) {
		draw(built);
		gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
		await nextTask();
	}
	prepared.set(id, built);
	const shadedPerPixel = config.model ? overdraw(built, config.size) : undefined;
	renderer.setClearColor(0x000000, 0);
	draw(built); // read back in the same task: the buffer is kept
	return { coverage: coverage(config.size), triangles: built.triangles, shadedPerPixel };
};

/**
 * Times `frames` frames of a prepared scene: every frame wall-timed around render + a 1-pixel
 * readPixels (which waits for the GPU) and, where the timer query exists, GPU-timed too.
 *
 * @returns {Promise<{wallMs: number[], gpuMs: number[], timer: string|null, disjoint: number}>}
 */
window.benchFrames = async (id, frames) => {
	const built = prepared.get(id);
	const pixel = new Uint8Array(4);
	const timer = new FrameTimer(gl);
	const wallMs = [];
	for (let i = 0; i < frames; i++) {
		const start = performance.now();
		timer.begin();
		draw(built);
		timer.end();
		gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
		wallMs.push(performance.now() - start);
		await nextTask();
		timer.poll();
	}
	const gpuMs = await timer.drain();
	return {
		wallMs,
		gpuMs,
		timer: timer.available ? "EXT_disjoint_timer_query_webgl2" : null,
		disjoint: timer.disjoint,
	};
};

window.benchRelease = () => {
	for (const built of prepared.values()) built.dispose();
	prepared.clear();
};

/**
 * Renders the scene into an RGBA32F target (linear radiance). As the reference, keeps it; else
 * compares it with the reference over the pixels both cover: RMSE over RGB and PSNR with the
 * reference's largest value as the peak. With `preview`, also returns the tone-mapped canvas
 * frame as a PNG data URL.
 *
 * @param {SceneConfig} config
 * @param {{reference?: boolean, preview?: boolean}} [options]
 */
window.benchImage = async (config, options = {}) => {
	const { size } = config;
	const built = await buildScene(config);
	const { dispose } = built;
	const target = new WebGLRenderTarget(size, size, {
		type: FloatType,
		format: RGBAFormat,
		minFilter: NearestFilter,
		magFilter: NearestFilter,
	});
	try {
		renderer.setRenderTarget(target);
		renderer.setClearColor(0x000000, 0);
		draw(built);
		const pixels = new Float32Array(size * size * 4);
		renderer.readRenderTargetPixels(target, 0, 0, size, size, pixels);
		renderer.setRenderTarget(null);
		let preview = null;
		if (options.preview) {
			renderer.setSize(size, size, false);
			draw(built);
			preview = canvas.toDataURL("image/png");
		}
		let nonFinite = 0;
		for (const v of pixels) if (!Number.isFinite(v)) nonFinite++;
		if (options.reference) {
			reference = pixels;
			let peak = 0;
			for (let i = 0; i < pixels.length; i += 4)
				if (pixels[i + 3] > 0) peak = Math.max(peak, pixels[i], pixels[i + 1], pixels[i + 2]);
			return { peak, nonFinite, preview };
		}
		if (!reference || reference.length !== pixels.length)
			throw new Error("benchImage: no reference image of this size");
		let peak = 0;
		let sum = 0;
		let count = 0;
		for (let i = 0; i < pixels.length; i += 4) {
			if (!(pixels[i + 3] > 0 && reference[i + 3] > 0)) continue;
			for (let c = 0; c < 3; c++) {
				const d = pixels[i + c] - reference[i + c];
				sum += d * d;
				peak = Math.max(peak, reference[i + c]);
			}
			count += 3;
		}
		const rmse = Math.sqrt(sum / Math.max(count, 1));
		return { rmse, psnrDb: 20 * Math.log10(peak / rmse), peak, pixels: count / 3, nonFinite, preview };
	} finally {
		renderer.setRenderTarget(null);
		target.dispose();
		dispose();
	}
};

window.benchRenderer = () => {
	const info = gl.getExtension("WEBGL_debug_renderer_info");
	return {
		renderer: info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
		timerQuery: Boolean(gl.getExtension("EXT_disjoint_timer_query_webgl2")),
	};
};
window.benchReady = true;
