import { LoadingManager } from "three";
import transcoderUrl from "three/examples/jsm/libs/basis/basis_transcoder.js?url";
import wasmUrl from "three/examples/jsm/libs/basis/basis_transcoder.wasm?url";
import { KTX2Loader } from "three/examples/jsm/loaders/KTX2Loader.js";
import { decoderError } from "./decoderError.js";

// KHR_texture_basisu (issue 17): KTX2 textures of a glTF's own (standard) materials, Basis
// Universal compressed. Fetched by createGltfLoader only for a model that uses it. KTX2Loader
// loads the transcoder by name from a folder (`basis_transcoder.js`, `.wasm`); Vite emits the two
// files with hashed names (`?url`), so a LoadingManager maps the names in that folder to them.
// The transcoder runs in blob: workers (CSP worker-src blob:) and compiles the wasm it is sent
// (script-src 'wasm-unsafe-eval').

export const EXTENSION = "KHR_texture_basisu";
const DECODER = "the Basis Universal transcoder";
const FOLDER = "spmm-basis-transcoder/"; // a name only: never requested
const FILES = new Map([
	[`${FOLDER}basis_transcoder.js`, transcoderUrl],
	[`${FOLDER}basis_transcoder.wasm`, wasmUrl],
]);
/** Workers (each with its own wasm heap): transcoding is a one-off at a model's load. */
const WORKER_LIMIT = 2;

class NamedKTX2Loader extends KTX2Loader {
	parse(buffer, onLoad, onError) {
		return super.parse(buffer, onLoad, (error) => onError?.(decoderError(EXTENSION, DECODER, error)));
	}
}

let shared = null;

/**
 * Gives `loader` (a GLTFLoader) the page's one KTX2Loader. The formats it transcodes to are those
 * of the first renderer it is given (detectSupport): every WebGL2 context of a page is on the same
 * browser and GPU, so they have the same compressed formats.
 * @param {import("three").WebGLRenderer} renderer
 */
export function attach(loader, renderer) {
	if (!shared) {
		const manager = new LoadingManager();
		manager.setURLModifier((url) => FILES.get(url) ?? url);
		shared = new NamedKTX2Loader(manager)
			.setTranscoderPath(FOLDER)
			.setWorkerLimit(WORKER_LIMIT)
			.detectSupport(renderer);
	}
	loader.setKTX2Loader(shared);
}

/** Ends the workers; the next model with KTX2 textures starts new ones. */
export function dispose() {
	shared?.dispose();
	shared = null;
}
