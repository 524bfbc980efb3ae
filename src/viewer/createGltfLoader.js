import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { gltfExtensionsUsed } from "./gltfExtensionsUsed.js";

// glTF models compressed as CAD exports often are (issue 17; docs/models.md): Draco or meshopt
// geometry, Basis Universal KTX2 textures. The decoders ship with the build (no CDN) and are
// fetched only when a model uses their extension: a model without them costs no byte more, and
// the first load's JavaScript does not carry them.
//
// One decoder of each kind per page, shared by every viewer and model (workers and wasm heaps are
// not made per model). They live as long as the page; disposeGltfDecoders() ends their workers
// (for a page that is done with 3D), and the next model that needs one starts it again. A
// Viewer's dispose() leaves them: other viewers on the page may share them.

/**
 * The extensions with a decoder, and how to fetch it. Each module exports attach(loader, renderer,
 * extension), which gives the GLTFLoader the page's decoder (or rejects naming the extension), and
 * dispose().
 */
const DECODERS = {
	KHR_draco_mesh_compression: {
		decoder: "the Draco decoder",
		load: () => import("./decoders/dracoDecoder.js"),
	},
	EXT_meshopt_compression: {
		decoder: "the meshopt decoder",
		load: () => import("./decoders/meshoptDecoder.js"),
	},
	// The ratified name of the same compression: three r187 reads both with one decoder.
	KHR_meshopt_compression: {
		decoder: "the meshopt decoder",
		load: () => import("./decoders/meshoptDecoder.js"),
	},
	KHR_texture_basisu: {
		decoder: "the Basis Universal transcoder",
		load: () => import("./decoders/basisTranscoder.js"),
	},
};
export const DECODED_EXTENSIONS = Object.freeze(Object.keys(DECODERS));

/** extension → the Promise of its decoder's module, once a model needed it. */
const loaded = new Map();

function decoderModule(extension) {
	if (!loaded.has(extension)) {
		const { decoder, load } = DECODERS[extension];
		const pending = load().catch((error) => {
			loaded.delete(extension); // a later model tries again (the network may be back)
			// Not decoderError (decoders/): that module would then be in the first load's chunks.
			throw new Error(`${extension}: ${decoder} could not be loaded (${error?.message ?? error})`, {
				cause: error,
			});
		});
		loaded.set(extension, pending);
	}
	return loaded.get(extension);
}

/** A GLTFLoader that, before parsing, fetches and attaches the decoders the model's extensions need. */
class DecodingGLTFLoader extends GLTFLoader {
	#renderer;

	constructor(renderer, manager) {
		super(manager);
		this.#renderer = renderer;
	}

	parse(data, path, onLoad, onError) {
		const needed = gltfExtensionsUsed(data).filter((name) => Object.hasOwn(DECODERS, name));
		if (needed.length === 0) return super.parse(data, path, onLoad, onError);
		Promise.all(needed.map((name) => decoderModule(name).then((m) => m.attach(this, this.#renderer, name))))
			.then(() => super.parse(data, path, onLoad, onError))
			.catch((error) => onError?.(error));
	}
}

/**
 * A GLTFLoader for the viewer: it reads Draco (KHR_draco_mesh_compression) and meshopt
 * (EXT_meshopt_compression, KHR_meshopt_compression) geometry and KTX2 textures
 * (KHR_texture_basisu), each decoder fetched the first time a model uses its extension. A decoder
 * that fails rejects with an Error that names the extension (the caller names the model).
 * @param {import("three").WebGLRenderer} renderer - the KTX2 textures are transcoded for its formats
 * @returns {GLTFLoader}
 */
export function createGltfLoader(renderer) {
	return new DecodingGLTFLoader(renderer);
}

/** Ends the page's decoder workers (see above); resolves when they are gone. */
export async function disposeGltfDecoders() {
	const modules = await Promise.allSettled(loaded.values());
	loaded.clear();
	await Promise.all(modules.map((result) => (result.status === "fulfilled" ? result.value.dispose() : null)));
}
