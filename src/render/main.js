import { fetchBytes } from "../material/fetchFile.js";
import { UNLIMITED } from "../viewer/cameraMath.js";
import { Viewer } from "../viewer/Viewer.js";

// Entry of render.html, the page scripts/render.mjs drives for headless rendering. It renders
// nothing on its own: the script calls window.spmmRender() once a job, which loads the scene,
// accumulates the requested samples per pixel at the requested size (the converged mean, the
// same bytes on every run: docs/rendering.md) and returns the encoded image (base64).
// Failures come back as {kind, message, url?} with kind "webgl", "scene" or "asset", which the
// script maps to its exit codes (docs/render.md).
//
// One viewer serves every job of a batch (issue 17, "Batch rendering"): the materials a job names
// again stay in its loader cache (viewer.loads, kept while the next scene loads), and the models'
// bytes stay here, so a model is parsed again but not fetched again. The shader programs stay
// too (keepPrograms): compiling them is most of a frame's time on SwiftShader.

class AssetError extends Error {
	constructor(url, cause) {
		super(cause.message, { cause });
		this.url = url;
	}
}

/** Tells the script which loads run (window.spmmReport, exposed by it), tags failures with the URL. */
async function tracked(url, load) {
	window.spmmReport?.({ type: "start", url });
	try {
		const result = await load();
		window.spmmReport?.({ type: "done", url });
		return result;
	} catch (error) {
		window.spmmReport?.({ type: "failed", url });
		throw new AssetError(url, error);
	}
}

/** url → the Promise of a model's bytes, for the jobs after the first that name it. */
const modelBytes = new Map();

function bytesOf(url) {
	if (!modelBytes.has(url)) {
		const load = fetchBytes(url);
		load.catch(() => modelBytes.delete(url)); // a later job may find it
		modelBytes.set(url, load);
	}
	return modelBytes.get(url);
}

/**
 * The viewer, with every model and material load tracked, and no frames of its own: the page
 * shows nothing, and screenshot() renders what it returns (renderSamples), so the animation
 * frames that every change asks for (up to the scene's samples) would only take the CPU from
 * the next job.
 */
class RenderViewer extends Viewer {
	render() {}

	loadModel(options) {
		return tracked(options.url, async () =>
			super.loadModel(options.url ? { ...options, bytes: await bytesOf(options.url) } : options),
		);
	}

	loadMaterial(id, url, settings) {
		return tracked(url, () => super.loadMaterial(id, url, settings));
	}

	/** A slot the model lacks is the scene's fault: named by its field, as validateScene does. */
	assignMaterial(modelId, slot, materialId, options) {
		try {
			return super.assignMaterial(modelId, slot, materialId, options);
		} catch (error) {
			const i = this.document?.assignments.findIndex((a) => a.model === modelId && a.slot === slot);
			throw new Error(`${this.where}: field assignments/${i}/slot: ${error.message}`, { cause: error });
		}
	}
}

function webglRenderer(gl) {
	const info = gl.getExtension("WEBGL_debug_renderer_info");
	return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
}

function base64(bytes) {
	let binary = "";
	for (let i = 0; i < bytes.length; i += 0x8000) {
		binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
	}
	return btoa(binary);
}

/**
 * One material of each shader program three has compiled, kept from being disposed: loadScene
 * disposes the last scene's material instances, and with the last user of a shader's source
 * three forgets it (WebGLShaderCache) and deletes its program, so the next job's materials of the
 * same kind would compile again, seconds a job for the demo shoe on SwiftShader. Kept, the next
 * job's instances find the program in three's cache (by the shader source and parameters,
 * WebGLPrograms.acquireProgram). What stays is one material object a program, as many as the
 * distinct material kinds of a batch (their textures' GPU memory is given back all the same).
 */
const keepers = new Map(); // program → the material kept for it
function keepPrograms(viewer) {
	const { properties } = viewer.renderer;
	viewer.scene.traverse((object) => {
		if (!object.isMesh) return;
		for (const material of [object.material].flat()) {
			const program = properties.get(material).currentProgram;
			if (!program || keepers.has(program)) continue;
			keepers.set(program, material);
			material.dispose = () => {}; // its program and shader stages stay in three's caches
		}
	});
}

let viewer = null; // made by the first job, kept for the next
let shaderErrors = []; // of the job being rendered

/** The page's viewer, made on the first call; throws when WebGL2 cannot start. */
function renderViewer(width, height) {
	if (viewer) return viewer;
	const canvas = document.getElementById("render");
	const made = new RenderViewer(canvas, { width, height });
	// A render shows the scene's camera exactly, however near or low (the limits are for users).
	made.setCameraLimits(UNLIMITED);
	// Called instead of three's console.error, so a shader that fails to compile fails the run
	// (exit 5) rather than giving a picture without the material.
	made.renderer.debug.onShaderError = (gl, program, vertexShader, fragmentShader) => {
		const logs = [vertexShader, fragmentShader].map((s) => gl.getShaderInfoLog(s)).filter(Boolean);
		shaderErrors.push(logs.join("\n").trim() || gl.getProgramInfoLog(program) || "link failed");
	};
	viewer = made;
	return viewer;
}

/**
 * @param {{scene: object, baseUrl: string, where: string, width: number, height: number,
 *   samples: number, screenshot?: object}} job - screenshot: Viewer.screenshot's options
 *   (mimeType, quality, bitDepth); frameMs of the result: the time of all the samples
 * @returns {Promise<{ok: true, image: string, renderer: string, loadMs: number, frameMs: number}
 *   | {ok: false, kind: "webgl"|"scene"|"asset", message: string, url?: string}>}
 */
async function spmmRender({ scene, baseUrl, where, width, height, samples, screenshot = {} }) {
	let viewer;
	shaderErrors = [];
	try {
		viewer = renderViewer(width, height);
	} catch (error) {
		return { ok: false, kind: "webgl", message: `WebGL2 could not start: ${error.message}` };
	}
	if (viewer.contextLost) return { ok: false, kind: "webgl", message: "the WebGL context was lost" };
	const renderer = webglRenderer(viewer.renderer.getContext());
	const start = performance.now();
	viewer.document = scene;
	viewer.where = where;
	try {
		// One tier: a render waits for the finished picture anyway (no first-tier shaders to compile).
		await viewer.loadScene(scene, { baseUrl, where, streaming: false });
	} catch (error) {
		if (error instanceof AssetError)
			return { ok: false, kind: "asset", message: error.message, url: error.url };
		return { ok: false, kind: "scene", message: error.message };
	}
	// The app goes on under the studio environment when a scene's fails; a render must not (issue 15).
	if (viewer.environmentError) {
		const url = new URL(scene.environment?.url ?? "", baseUrl).href;
		return { ok: false, kind: "asset", message: viewer.environmentError.message, url };
	}
	const loadMs = performance.now() - start;
	// Every load has finished; screenshot() accumulates the samples at this size and reads the
	// mean back in the same task, so the frames that requestRender() queued cannot race it.
	viewer.setSize(width, height);
	let image;
	try {
		image = await viewer.screenshot({ width, height, samples, ...screenshot });
	} catch (error) {
		if (viewer.contextLost) return { ok: false, kind: "webgl", message: "the WebGL context was lost" };
		return { ok: false, kind: "webgl", message: `the screenshot failed: ${error.message}` };
	}
	if (viewer.contextLost) return { ok: false, kind: "webgl", message: "the WebGL context was lost" };
	keepPrograms(viewer);
	if (shaderErrors.length) {
		return { ok: false, kind: "webgl", message: `a shader failed to compile:\n${shaderErrors.join("\n")}` };
	}
	return { ok: true, image: base64(image), renderer, loadMs, frameMs: viewer.lastFrameMs };
}

window.spmmRender = spmmRender;
document.body.dataset.state = "ready";
