import wasmUrl from "three/examples/jsm/libs/draco/gltf/draco_decoder.wasm?url";
import wrapperUrl from "three/examples/jsm/libs/draco/gltf/draco_wasm_wrapper.js?url";
import { DRACOLoader } from "three/examples/jsm/loaders/DRACOLoader.js";
import { decoderError } from "./decoderError.js";

// KHR_draco_mesh_compression (issue 17). Fetched by createGltfLoader only for a model that uses it.
// The decoder is three's glTF build of Draco (examples/jsm/libs/draco/gltf/, WebAssembly): Vite
// emits its two files with hashed names (`?url`), and DRACOLoader is given their URLs, not a
// folder (its default URLs, relative to its own module, break when Vite pre-bundles three in dev).
// The wrapper runs in blob: workers (CSP worker-src blob:) and compiles the wasm it is sent
// (script-src 'wasm-unsafe-eval').

const EXTENSION = "KHR_draco_mesh_compression";
const DECODER = "the Draco decoder";
/** Workers (each with its own wasm heap): decoding is a one-off at a model's load. */
const WORKER_LIMIT = 2;

class NamedDRACOLoader extends DRACOLoader {
	decodeGeometry(buffer, taskConfig) {
		return super.decodeGeometry(buffer, taskConfig).catch((error) => {
			throw decoderError(EXTENSION, DECODER, error);
		});
	}
}

let shared = null;

/** Gives `loader` (a GLTFLoader) the page's one DRACOLoader. */
export function attach(loader) {
	shared ??= new NamedDRACOLoader()
		.setDecoderPath({ js: wrapperUrl, wasm: wasmUrl })
		.setWorkerLimit(WORKER_LIMIT);
	loader.setDRACOLoader(shared);
}

/** Ends the workers; the next model that needs Draco starts new ones. */
export function dispose() {
	shared?.dispose();
	shared = null;
}
