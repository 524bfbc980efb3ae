import { LoadingManager } from "three";
import transcoderUrl from "three/examples/jsm/libs/basis/basis_transcoder.js?url";
import wasmUrl from "three/examples/jsm/libs/basis/basis_transcoder.wasm?url";
import { KTX2Loader } from "three/examples/jsm/loaders/KTX2Loader.js";
import { decoderError } from "./decoderError.js";
import { withoutDynamicExecution } from "./withoutDynamicExecution.js";

// KHR_texture_basisu (issue 17): KTX2 textures of a glTF's own (standard) materials, Basis
// Universal compressed. Fetched by createGltfLoader only for a model that uses it. KTX2Loader
// loads the transcoder by name from a folder (`basis_transcoder.js`, `.wasm`); Vite emits the two
// files with hashed names (`?url`), so a LoadingManager maps the two names to them.
// The transcoder runs in blob: workers (CSP worker-src blob:) and compiles the wasm it is sent
// (script-src 'wasm-unsafe-eval'); its JavaScript is rewritten first, so that it needs no
// 'unsafe-eval' (withoutDynamicExecution.js), and given to KTX2Loader as a blob: URL.

const EXTENSION = "KHR_texture_basisu";
const DECODER = "the Basis Universal transcoder";
const FOLDER = "spmm-basis-transcoder/"; // a name only: never requested
const JS = `${FOLDER}basis_transcoder.js`;
const WASM = `${FOLDER}basis_transcoder.wasm`;
/** Workers (each with its own wasm heap): transcoding is a one-off at a model's load. */
const WORKER_LIMIT = 2;

class NamedKTX2Loader extends KTX2Loader {
	parse(buffer, onLoad, onError) {
		return super.parse(buffer, onLoad, (error) => onError?.(decoderError(EXTENSION, DECODER, error)));
	}
}

/** The transcoder's JavaScript without dynamic execution, as a blob: URL. */
async function transcoderBlobUrl() {
	let source;
	try {
		const response = await fetch(transcoderUrl);
		if (!response.ok) throw new Error(`HTTP ${response.status} for ${transcoderUrl}`);
		source = await response.text();
	} catch (error) {
		throw decoderError(EXTENSION, DECODER, error, "could not be loaded");
	}
	let rewritten;
	try {
		rewritten = withoutDynamicExecution(source);
	} catch (error) {
		throw decoderError(EXTENSION, DECODER, error, "cannot run without 'unsafe-eval'");
	}
	return URL.createObjectURL(new Blob([rewritten], { type: "text/javascript" }));
}

let shared = null; // the Promise of {loader, blobUrl}

/**
 * Gives `loader` (a GLTFLoader) the page's one KTX2Loader. The formats it transcodes to are those
 * of the first renderer it is given (detectSupport): every WebGL2 context of a page is on the same
 * browser and GPU, so they have the same compressed formats.
 * @param {import("three").WebGLRenderer} renderer
 */
export async function attach(loader, renderer) {
	shared ??= transcoderBlobUrl().then((blobUrl) => {
		const manager = new LoadingManager();
		manager.setURLModifier((url) => (url === JS ? blobUrl : url === WASM ? wasmUrl : url));
		const ktx2 = new NamedKTX2Loader(manager)
			.setTranscoderPath(FOLDER)
			.setWorkerLimit(WORKER_LIMIT)
			.detectSupport(renderer);
		return { loader: ktx2, blobUrl };
	});
	try {
		loader.setKTX2Loader((await shared).loader);
	} catch (error) {
		shared = null; // a later model tries again
		throw error;
	}
}

/** Ends the workers; the next model with KTX2 textures starts new ones. */
export async function dispose() {
	const done = shared;
	shared = null;
	const { loader, blobUrl } = (await done?.catch(() => null)) ?? {};
	loader?.dispose();
	if (blobUrl) URL.revokeObjectURL(blobUrl);
}
