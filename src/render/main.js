import { UNLIMITED } from "../viewer/cameraMath.js";
import { Viewer } from "../viewer/Viewer.js";

// Entry of render.html, the page scripts/render.mjs drives for headless rendering. It renders
// nothing on its own: the script calls window.spmmRender() once, which loads the scene,
// accumulates the requested samples per pixel at the requested size (the converged mean, the
// same bytes on every run: docs/rendering.md) and returns it as PNG bytes (base64).
// Failures come back as {kind, message, url?} with kind "webgl", "scene" or "asset", which the
// script maps to its exit codes (docs/render.md).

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

/** The viewer, with every model and material load tracked. */
class RenderViewer extends Viewer {
	loadModel(options) {
		return tracked(options.url, () => super.loadModel(options));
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
 * @param {{scene: object, baseUrl: string, where: string, width: number, height: number,
 *   samples: number}} job - frameMs of the result: the time of all the samples
 * @returns {Promise<{ok: true, png: string, renderer: string, loadMs: number, frameMs: number}
 *   | {ok: false, kind: "webgl"|"scene"|"asset", message: string, url?: string}>}
 */
async function spmmRender({ scene, baseUrl, where, width, height, samples }) {
	const canvas = document.getElementById("render");
	let viewer;
	const shaderErrors = [];
	try {
		viewer = new RenderViewer(canvas, { width, height });
		// A render shows the scene's camera exactly, however near or low (the limits are for users).
		viewer.setCameraLimits(UNLIMITED);
		// Called instead of three's console.error, so a shader that fails to compile fails the run
		// (exit 5) rather than giving a picture without the material.
		viewer.renderer.debug.onShaderError = (gl, program, vertexShader, fragmentShader) => {
			const logs = [vertexShader, fragmentShader].map((s) => gl.getShaderInfoLog(s)).filter(Boolean);
			shaderErrors.push(logs.join("\n").trim() || gl.getProgramInfoLog(program) || "link failed");
		};
	} catch (error) {
		return { ok: false, kind: "webgl", message: `WebGL2 could not start: ${error.message}` };
	}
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
	const png = await viewer.screenshot({ width, height, samples });
	if (viewer.contextLost) return { ok: false, kind: "webgl", message: "the WebGL context was lost" };
	if (shaderErrors.length) {
		return { ok: false, kind: "webgl", message: `a shader failed to compile:\n${shaderErrors.join("\n")}` };
	}
	return { ok: true, png: base64(png), renderer, loadMs, frameMs: viewer.lastFrameMs };
}

window.spmmRender = spmmRender;
document.body.dataset.state = "ready";
