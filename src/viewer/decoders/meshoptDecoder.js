import { MeshoptDecoder } from "three/examples/jsm/libs/meshopt_decoder.module.js";
import { decoderError } from "./decoderError.js";

// EXT_meshopt_compression and KHR_meshopt_compression, its ratified name (issue 17). Fetched by
// createGltfLoader only for a model that uses one. three's meshopt decoder carries its
// WebAssembly inline and compiles it when this module is first imported (script-src
// 'wasm-unsafe-eval'); it decodes on the main thread (hundreds of MB a second, so no workers),
// so there is nothing to dispose.

/** What a decoding error names: the one decoder serves both extensions and is not told which. */
const EXTENSIONS = "EXT_meshopt_compression/KHR_meshopt_compression";
const DECODER = "the meshopt decoder";

/** GLTFLoader's decoder interface, with failures that name the extension. */
const named = {
	supported: MeshoptDecoder.supported,
	ready: MeshoptDecoder.ready,
	decodeGltfBufferAsync: (count, stride, source, mode, filter) =>
		MeshoptDecoder.decodeGltfBufferAsync(count, stride, source, mode, filter).catch((error) => {
			throw decoderError(EXTENSIONS, DECODER, error);
		}),
};

/** Gives `loader` (a GLTFLoader) the meshopt decoder, once its WebAssembly has compiled. */
export async function attach(loader, _renderer, extension = EXTENSIONS) {
	if (!MeshoptDecoder.supported)
		throw decoderError(extension, DECODER, "this browser has no WebAssembly", "cannot run");
	try {
		await MeshoptDecoder.ready;
	} catch (error) {
		throw decoderError(extension, DECODER, error, "could not start");
	}
	loader.setMeshoptDecoder(named);
}

export function dispose() {}
