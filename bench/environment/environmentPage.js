import { UNLIMITED } from "../../src/viewer/cameraMath.js";
import { loadEnvironment, STUDIO_ENVIRONMENT_URL } from "../../src/viewer/loadEnvironment.js";
import { Viewer } from "../../src/viewer/Viewer.js";
import { coverageMask, displayImage, median, psnr } from "../filtering/imageMetrics.js";

// Browser side of `npm run bench:environment` (bench/environment/benchEnvironment.mjs drives it):
// issue 15's measurements of the SPMMs under the studio environment. Accuracy runs isolate the
// environment's sampling: no camera jitter, the nearest filter (one texel a pixel, the same on
// every sample), no key light, no contact shadow, the standard-material parts hidden (they get
// three's PMREM in every setting), a black background (the mean's alpha is the SPMM's coverage).
// Images are compared as displayed (Neutral tone mapping, sRGB; bench/filtering/imageMetrics.js).
const canvas = document.getElementById("viewer");
let viewer;
const references = new Map(); // scene → {display, mask}

const ACCURACY_KNOBS = { filter: "nearest" };
const SCENES = {
	sphere: {
		format: "spmm-scene",
		version: 2,
		models: [{ id: "sphere", url: "/models/sphere.glb" }],
		materials: [{ id: "leather", url: "/materials/leather/manifest.json" }],
		assignments: [{ model: "sphere", slot: "surface", material: "leather" }],
		camera: { position: [0, 0.03, 0.14], target: [0, 0, 0], fovDeg: 30 },
	},
};

async function sceneDocument(name) {
	if (SCENES[name]) return SCENES[name];
	return (await fetch("/scenes/demo.json")).json();
}

window.benchLoad = async ({ scene, width, height }) => {
	viewer?.dispose();
	viewer = new Viewer(canvas, { width, height, pixelRatio: 1 });
	viewer.setCameraLimits(UNLIMITED); // the committed figures' cameras, exactly
	const document = await sceneDocument(scene);
	await viewer.loadScene(
		{ ...document, environment: {}, background: "#000000", shadow: { intensity: 0 } },
		{ baseUrl: new URL("/scenes/demo.json", location.href).href },
	);
	references.clear();
	const slots = [];
	for (const model of viewer.models.values()) {
		for (const [slot, meshes] of model.slots) slots.push({ slot, spmm: meshes[0].material.isSPMMMaterial });
	}
	return { renderer: rendererName(), slots, camera: viewer.getScene().camera };
};

function rendererName() {
	const gl = viewer.renderer.getContext();
	const info = gl.getExtension("WEBGL_debug_renderer_info");
	return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

/** Accuracy setup: the environment alone on the SPMMs (see the header). */
async function accuracySetup({ lights, sampling, offset = 0 }) {
	viewer.jitter = false;
	viewer.setKnobs(ACCURACY_KNOBS);
	viewer.setLights([]);
	for (const model of viewer.models.values())
		model.root.traverse((o) => {
			if (o.isMesh) o.visible = Boolean(o.material.isSPMMMaterial || o.material.userData?.fullQuality);
		});
	await viewer.setEnvironment({ lights, sampling });
	viewer.environment.sampleOffset = offset;
}

function mean(samples) {
	viewer.renderSamples(samples);
	return viewer.readMean();
}

/**
 * The Monte Carlo reference of the current scene: `frames` samples of `lights` importance-sampled
 * directions (stratified over that many median-cut regions), twice, from independent sample
 * ranges; the reference is their mean, and their PSNR against each other gives its own noise.
 */
window.benchReference = async ({ lights, frames }) => {
	await accuracySetup({ lights, sampling: "accumulate", offset: 0 });
	const a = mean(frames);
	await accuracySetup({ lights, sampling: "accumulate", offset: 1 << 20 });
	const b = mean(frames);
	const mask = coverageMask(a);
	const both = { width: a.width, height: a.height, data: a.data.map((v, i) => (v + b.data[i]) / 2) };
	const display = displayImage(both);
	references.set("reference", { display, mask });
	const halves = psnr(displayImage(a), displayImage(b), mask);
	// Two independent halves differ by twice one half's variance; the mean of both has half of
	// one half's: its error is 6.02 dB below the halves' mutual PSNR.
	return {
		covered: mask.reduce((s, v) => s + v, 0),
		samplesPerPixel: 2 * (frames - 1) * lights,
		halvesPsnr: halves,
		referencePsnr: halves + 10 * Math.log10(4),
	};
};

/** PSNR (dB) against the reference of `samples` samples with `lights` lights and `sampling`. */
window.benchPsnr = async ({ lights, sampling, samples }) => {
	await accuracySetup({ lights, sampling, offset: 1 << 24 });
	const ref = references.get("reference");
	return psnr(displayImage(mean(samples)), ref.display, ref.mask);
};

/** PNG (base64) of the accuracy setting's picture. */
window.benchAccuracyPng = async ({ lights, sampling, samples }) => {
	await accuracySetup({ lights, sampling, offset: 1 << 24 });
	const png = await viewer.screenshot({ samples });
	return base64(png);
};

/**
 * The median time (ms) of one frame of a lighting setup, rendered as the viewer does (jitter on,
 * the stochastic filter, every part shown): {environment lights or 0, how many of them have a
 * shadow map, key light, its shadow map, contact shadow}. Each frame is one sample of an accumulation (renderSamples(1), timed by the
 * viewer, GPU work included).
 */
window.benchFrame = async ({ envLights, envShadows = 0, keyLight, keyShadow, contactShadow, frames }) => {
	viewer.jitter = true;
	viewer.setKnobs({ filter: "stochastic" });
	for (const model of viewer.models.values())
		model.root.traverse((o) => {
			if (o.isMesh) o.visible = true;
		});
	await viewer.setEnvironment(
		envLights ? { lights: envLights, sampling: "median-cut", shadows: envShadows } : null,
	);
	viewer.setLights(keyLight ? [{ direction: [0.5, 0.9, 0.7], intensity: 2, castShadow: keyShadow }] : []);
	viewer.setShadow({ intensity: contactShadow ? 0.7 : 0 });
	viewer.renderSamples(1); // compiles, and draws the shadow maps once
	const times = [];
	for (let i = 0; i < frames; i++) {
		viewer.renderSamples(1);
		times.push(viewer.lastFrameMs);
	}
	return median(times);
};

/** The contact shadow's update (ms, median of `repeats`): what a model change costs. */
window.benchContactShadow = ({ repeats }) => {
	const roots = [...viewer.models.values()].map((m) => m.root);
	const times = [];
	for (let i = 0; i < repeats; i++) {
		const start = performance.now();
		viewer.contactShadow.update(viewer.renderer, viewer.scene, roots);
		viewer.accumulator.finish();
		times.push(performance.now() - start);
	}
	return median(times);
};

/**
 * The environment's preprocessing at load (ms, medians of `repeats`): parsing the file, the PMREM,
 * the median cut and the sampler's tables, for `url` (default: the studio environment).
 */
window.benchPreprocess = async ({ url = STUDIO_ENVIRONMENT_URL, lights, repeats }) => {
	const rows = [];
	for (let i = 0; i < repeats; i++) {
		const map = await loadEnvironment(url);
		const environment = viewer.environment;
		environment.count = lights;
		environment.setMap(map);
		viewer.accumulator.finish();
		rows.push({ parseMs: map.parseMs, ...environment.timings, width: map.width, height: map.height });
	}
	const pick = (key) => median(rows.map((r) => r[key]));
	const out = { width: rows[0].width, height: rows[0].height };
	for (const key of ["parseMs", "pmremMs", "medianCutMs", "samplerMs"]) out[key] = pick(key);
	out.totalMs = median(rows.map((r) => r.parseMs + r.pmremMs + r.medianCutMs + r.samplerMs));
	return out;
};

/** PNG (base64) of the scene as the viewer shows it: the demo's lighting, `samples` spp. */
window.benchViewPng = async ({ samples }) => {
	viewer.jitter = true;
	viewer.setKnobs({ filter: "stochastic" });
	const png = await viewer.screenshot({ samples });
	return base64(png);
};

function base64(bytes) {
	let binary = "";
	for (let i = 0; i < bytes.length; i += 0x8000)
		binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
	return btoa(binary);
}

window.benchReady = true;
