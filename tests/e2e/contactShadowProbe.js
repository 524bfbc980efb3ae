import {
	BoxGeometry,
	Color,
	DirectionalLight,
	FloatType,
	Group,
	Mesh,
	MeshBasicMaterial,
	MeshStandardMaterial,
	OrthographicCamera,
	PerspectiveCamera,
	PlaneGeometry,
	Scene,
	Vector4,
	WebGLRenderer,
	WebGLRenderTarget,
} from "three";
import { Accumulator } from "../../src/viewer/Accumulator.js";
import { ContactShadow } from "../../src/viewer/ContactShadow.js";

// Contact shadow probe page (tests/e2e/contactShadow.test.js). One model: a 0.2 m box
// (MeshStandardMaterial) floating `gap` above y = 0 with its centre at BOX_CENTER in x and z,
// and a 2 cm post standing on y = 0 off to one side, so that the models' bottom (the plane) is
// y = 0 and the shadow is off the plane's centre in x and z (a mirrored map would show).
// Pictures are one sample of the viewer's Accumulator (a float target cleared to transparent
// black, the background left out) through an orthographic camera looking straight down at
// [-0.5, 0.5]² m, PIXELS² pixels: pixel (col, row) sees x = -0.5 + (col + 0.5) / PIXELS,
// z = -0.5 + (row + 0.5) / PIXELS.
export const PIXELS = 160;
const BOX = 0.2;
const BOX_CENTER = { x: -0.1, z: -0.05 };
const POST = 0.02;

const canvas = document.getElementById("probe");
const renderer = new WebGLRenderer({ canvas, antialias: false });
renderer.setSize(PIXELS, PIXELS, false);
const accumulator = new Accumulator(renderer);
accumulator.setSize(PIXELS, PIXELS);
const scene = new Scene();
scene.background = new Color(0x20242a);
const light = new DirectionalLight(0xffffff, 3);
scene.add(light);
const model = new Group();
const box = new Mesh(new BoxGeometry(BOX, BOX, BOX), new MeshStandardMaterial({ color: 0xb0a080 }));
const post = new Mesh(new BoxGeometry(POST, POST, POST), new MeshStandardMaterial({ color: 0x808080 }));
post.position.set(0.25, POST / 2, 0.2);
model.add(box, post);
scene.add(model);
// An opaque white ground just under the plane, not one of the roots (shown on request).
const ground = new Mesh(
	new PlaneGeometry(2, 2).rotateX(-Math.PI / 2),
	new MeshBasicMaterial({ color: 0xffffff }),
);
ground.position.y = -0.01;
ground.visible = false;
scene.add(ground);
const top = new OrthographicCamera(-0.5, 0.5, 0.5, -0.5, 0.01, 10);
top.position.set(0, 2, 0);
top.up.set(0, 0, -1); // image up is -z, so rows from the top run along +z
top.lookAt(0, 0, 0);

let shadow = null;

/** A new ContactShadow in the scene, the box at `gap`, fitted; returns its state. */
function setup({ gap = 0.02, intensity = 1, softness = 1, resolution = 512 } = {}) {
	if (shadow) {
		scene.remove(shadow.object);
		shadow.dispose();
	}
	shadow = new ContactShadow({ resolution });
	shadow.intensity = intensity;
	shadow.softness = softness;
	scene.add(shadow.object);
	return place(gap);
}

/** Moves the box to `gap` above the ground and updates the shadow. */
function place(gap) {
	box.position.set(BOX_CENTER.x, gap + BOX / 2, BOX_CENTER.z);
	shadow.update(renderer, scene, [model]);
	return describe();
}

function describe() {
	const o = shadow.object;
	return {
		visible: shadow.visible,
		position: o.position.toArray(),
		scale: o.scale.toArray(),
		opacity: o.material.opacity,
		mapSize: shadow.mapSize,
	};
}

function setIntensity(value) {
	shadow.intensity = value;
	return describe();
}

function setSoftness(value) {
	shadow.softness = value;
	return { ...describe(), needsUpdate: shadow.needsUpdate };
}

/** Updates with `roots` given by name: "none" (empty list), "empty" (a group without meshes), "model". */
function updateWith(kind) {
	const roots = { none: [], empty: [new Group()], model: [model] }[kind];
	shadow.update(renderer, scene, roots);
	return describe();
}

/** One sample from above: RGBA per pixel, rows from the top. The model and the ground as asked. */
function renderTop({ showModel = false, showGround = false } = {}) {
	model.visible = showModel;
	ground.visible = showGround;
	try {
		accumulator.reset();
		accumulator.add(scene, top);
		const { data } = accumulator.readMean();
		return { pixels: PIXELS, data: Array.from(data) };
	} finally {
		model.visible = true;
		ground.visible = false;
	}
}

/**
 * update() from an odd renderer and scene state (the viewer's shadow maps too: enabled, not
 * automatic, due for the next frame, a light casting); the state before and after.
 */
function stateAroundUpdate() {
	const target = new WebGLRenderTarget(4, 4);
	const override = new MeshBasicMaterial();
	const background = scene.background;
	light.castShadow = true;
	renderer.shadowMap.enabled = true;
	renderer.shadowMap.autoUpdate = false;
	renderer.shadowMap.needsUpdate = true;
	renderer.setRenderTarget(target);
	renderer.setClearColor(0x336699, 0.25);
	renderer.autoClear = false;
	scene.overrideMaterial = override;
	const read = () => ({
		target: renderer.getRenderTarget() === target,
		clearColor: renderer.getClearColor(new Color()).getHex(),
		clearAlpha: renderer.getClearAlpha(),
		autoClear: renderer.autoClear,
		xr: renderer.xr.enabled,
		shadowMap: (({ enabled, autoUpdate, needsUpdate }) => ({ enabled, autoUpdate, needsUpdate }))(
			renderer.shadowMap,
		),
		override: scene.overrideMaterial === override,
		background: scene.background === background,
		viewport: renderer.getCurrentViewport(new Vector4()).toArray(),
		planeVisible: shadow.object.visible,
	});
	const before = read();
	try {
		shadow.update(renderer, scene, [model]);
		return { before, after: read() };
	} finally {
		renderer.setRenderTarget(null);
		renderer.setClearColor(0x000000, 1);
		renderer.autoClear = true;
		scene.overrideMaterial = null;
		light.castShadow = false;
		renderer.shadowMap.enabled = false;
		renderer.shadowMap.autoUpdate = true;
		target.dispose();
		override.dispose();
	}
}

/** What renderer.info.memory counts before a ContactShadow, after update + render, after dispose. */
function memoryAroundDispose() {
	if (shadow) {
		scene.remove(shadow.object);
		shadow.dispose();
		shadow = null;
	}
	renderTop({ showModel: true });
	const count = () => ({ ...renderer.info.memory });
	const before = count();
	const own = new ContactShadow();
	scene.add(own.object);
	own.update(renderer, scene, [model]);
	renderTop({ showModel: true });
	const used = count();
	scene.remove(own.object);
	own.dispose();
	const after = count();
	return { before, used, after };
}

/**
 * Wall times (ms) of `n` update() calls, each waited for by reading one texel of the map it
 * wrote (through a 1×1 float target: the GPU finishes the passes that the map depends on).
 */
function timeUpdates(n) {
	const target = new WebGLRenderTarget(1, 1, { type: FloatType, depthBuffer: false });
	const quad = new Mesh(new PlaneGeometry(2, 2), new MeshBasicMaterial({ map: shadow.object.material.map }));
	const camera = new OrthographicCamera();
	const pixel = new Float32Array(4);
	const wait = () => {
		renderer.setRenderTarget(target);
		renderer.render(quad, camera);
		renderer.setRenderTarget(null);
		renderer.readRenderTargetPixels(target, 0, 0, 1, 1, pixel);
	};
	try {
		wait();
		const times = [];
		for (let i = 0; i < n; i++) {
			const start = performance.now();
			shadow.update(renderer, scene, [model]);
			wait();
			times.push(performance.now() - start);
		}
		return times;
	} finally {
		target.dispose();
		quad.geometry.dispose();
		quad.material.dispose();
	}
}

/**
 * The cost of drawing the plane in a frame of the Accumulator at `size`² through a perspective
 * view: the scene's draw calls and triangles with the plane and without (one render of the scene
 * into a target, renderer.info), and wall times of `frames` frames each, alternating.
 */
function planeCost(size, frames) {
	accumulator.setSize(size, size);
	const camera = new PerspectiveCamera(30, 1, 0.01, 10);
	camera.position.set(0.6, 0.5, 0.8);
	camera.lookAt(0, 0.05, 0);
	const count = (withPlane) => {
		shadow.object.visible = withPlane;
		renderer.setRenderTarget(accumulator.sampleTarget);
		renderer.render(scene, camera);
		renderer.setRenderTarget(null);
		return { calls: renderer.info.render.calls, triangles: renderer.info.render.triangles };
	};
	const frame = (withPlane) => {
		shadow.object.visible = withPlane;
		accumulator.reset();
		const start = performance.now();
		accumulator.add(scene, camera);
		accumulator.finish();
		return performance.now() - start;
	};
	const visible = shadow.object.visible;
	try {
		const counts = { with: count(true), without: count(false) };
		frame(true); // compiles
		frame(false);
		const ms = { with: [], without: [] };
		for (let i = 0; i < frames; i++) {
			ms.with.push(frame(true));
			ms.without.push(frame(false));
		}
		// The share of the pixels that the plane darkens in this view.
		const without = accumulator.readMean().data;
		frame(true);
		const withPlane = accumulator.readMean().data;
		let darkened = 0;
		for (let i = 3; i < without.length; i += 4) if (withPlane[i] !== without[i]) darkened++;
		return { counts, ms, darkened: darkened / (size * size) };
	} finally {
		shadow.object.visible = visible;
		accumulator.setSize(PIXELS, PIXELS);
	}
}

window.contactShadowProbe = {
	setup,
	place,
	setIntensity,
	setSoftness,
	updateWith,
	renderTop,
	stateAroundUpdate,
	memoryAroundDispose,
	timeUpdates,
	planeCost,
	constants: { PIXELS, BOX, BOX_CENTER, POST },
};
window.contactShadowProbeReady = true;
