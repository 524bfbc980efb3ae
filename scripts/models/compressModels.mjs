#!/usr/bin/env node
// Test models for the glTF decoders (issue 17; docs/models.md), written with the field's tools
// (glTF Transform, Draco, meshoptimizer, a Basis Universal encoder):
// - shoe-draco.glb: the demo shoe with KHR_draco_mesh_compression (glTF Transform's defaults:
//   edgebreaker, positions 14 bits, normals 10, uvs 12, tangents 12);
// - shoe-meshopt.glb: the demo shoe with EXT_meshopt_compression (level "high": reordered,
//   positions quantised to 14 bits with KHR_mesh_quantization, normals 8; the shoe's uvs, in
//   centimetres, are outside [0, 1] and stay float);
// - poster-ktx2.glb: a 20 cm square facing +z, its standard (metallic-roughness) material's base
//   colour a KHR_texture_basisu texture (ETC1S, with mipmaps) of four colours, QUADRANT_COLORS.
// Not committed: tests/e2e/decoders.test.js writes them on each run (a second or two), so they
// always follow public/models/shoe.glb. Each file is written to a temporary name and renamed.
//
// usage: node scripts/models/compressModels.mjs [OUTPUT_FOLDER]   (default tests/e2e/__output__/models)
import { mkdirSync, renameSync, writeFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { Document, Logger, NodeIO } from "@gltf-transform/core";
import { ALL_EXTENSIONS, KHRTextureBasisu } from "@gltf-transform/extensions";
import { draco, meshopt } from "@gltf-transform/functions";
import draco3d from "draco3dgltf";
import { encodeToKTX2 } from "ktx2-encoder";
import { MeshoptDecoder, MeshoptEncoder } from "meshoptimizer";

export const SHOE = "public/models/shoe.glb";
export const DEFAULT_FOLDER = "tests/e2e/__output__/models";
/** The poster's texture, 8-bit sRGB, by quadrant as the image is seen (row 0 at the top). */
export const QUADRANT_COLORS = Object.freeze({
	topLeft: [220, 40, 30], // red
	topRight: [40, 190, 60], // green
	bottomLeft: [40, 70, 220], // blue
	bottomRight: [235, 215, 40], // yellow
});
const TEXTURE_SIZE = 64; // texels; each quadrant is 32 × 32, whole 4 × 4 blocks of ETC1S
const POSTER_SIZE = 0.2; // metres
// Errors only: the warnings are the expected ones above (uvs outside [0, 1] stay float).
const QUIET = new Logger(Logger.Verbosity.ERROR);

async function createIO() {
	await MeshoptEncoder.ready;
	await MeshoptDecoder.ready;
	return new NodeIO()
		.setLogger(QUIET)
		.registerExtensions(ALL_EXTENSIONS)
		.registerDependencies({
			"draco3d.encoder": await draco3d.createEncoderModule(),
			"draco3d.decoder": await draco3d.createDecoderModule(),
			"meshopt.encoder": MeshoptEncoder,
			"meshopt.decoder": MeshoptDecoder,
		});
}

function writeAtomically(file, bytes) {
	const temporary = `${file}.tmp-${process.pid}`;
	writeFileSync(temporary, bytes);
	renameSync(temporary, file);
}

/** RGBA texels of the four quadrants (row 0 at the top, as glTF's uv (0, 0) is). */
export function quadrantTexels(size = TEXTURE_SIZE) {
	const data = new Uint8Array(size * size * 4);
	const half = size / 2;
	for (let y = 0; y < size; y++)
		for (let x = 0; x < size; x++) {
			const key = `${y < half ? "top" : "bottom"}${x < half ? "Left" : "Right"}`;
			data.set([...QUADRANT_COLORS[key], 255], 4 * (y * size + x));
		}
	return data;
}

/** The quadrants as a Basis Universal (ETC1S) KTX2 file with mipmaps. */
export async function quadrantsKtx2() {
	const data = quadrantTexels();
	return encodeToKTX2(new Uint8Array(0), {
		isUASTC: false,
		generateMipmap: true,
		isSetKTX2SRGBTransferFunc: true, // a base colour texture is sRGB (glTF 2.0 §3.9.2)
		isPerceptual: true,
		enableDebug: false,
		// The texels are raw already: the "decoder" hands them over.
		imageDecoder: async () => ({ width: TEXTURE_SIZE, height: TEXTURE_SIZE, data }),
	});
}

/** The poster: a square in the xy plane, its base on y = 0, facing +z, with the KTX2 texture. */
async function posterDocument() {
	const document = new Document().setLogger(QUIET);
	const buffer = document.createBuffer();
	const h = POSTER_SIZE / 2;
	const accessor = (type, array) => document.createAccessor().setType(type).setArray(array).setBuffer(buffer);
	// Corners: top-left, top-right, bottom-left, bottom-right; uv (0, 0) is the image's top left.
	const position = accessor("VEC3", new Float32Array([-h, 2 * h, 0, h, 2 * h, 0, -h, 0, 0, h, 0, 0]));
	const normal = accessor("VEC3", new Float32Array([0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1]));
	const uv = accessor("VEC2", new Float32Array([0, 0, 1, 0, 0, 1, 1, 1]));
	const indices = accessor("SCALAR", new Uint16Array([0, 2, 1, 1, 2, 3]));
	document.createExtension(KHRTextureBasisu).setRequired(true);
	const texture = document
		.createTexture("quadrants")
		.setImage(await quadrantsKtx2())
		.setMimeType("image/ktx2")
		.setURI("quadrants.ktx2");
	const material = document
		.createMaterial("poster")
		.setBaseColorTexture(texture)
		.setMetallicFactor(0)
		.setRoughnessFactor(1);
	const primitive = document
		.createPrimitive()
		.setAttribute("POSITION", position)
		.setAttribute("NORMAL", normal)
		.setAttribute("TEXCOORD_0", uv)
		.setIndices(indices)
		.setMaterial(material);
	const mesh = document.createMesh("poster").addPrimitive(primitive);
	const node = document.createNode("poster").setMesh(mesh);
	document.createScene("Poster").addChild(node);
	return document;
}

/**
 * Writes shoe-draco.glb, shoe-meshopt.glb and poster-ktx2.glb into `folder`; returns their paths
 * by name ({draco, meshopt, ktx2}).
 */
export async function compressModels(folder = DEFAULT_FOLDER, shoe = SHOE) {
	mkdirSync(folder, { recursive: true });
	const io = await createIO();
	const files = {
		draco: join(folder, "shoe-draco.glb"),
		meshopt: join(folder, "shoe-meshopt.glb"),
		ktx2: join(folder, "poster-ktx2.glb"),
	};
	const dracoShoe = await io.read(shoe);
	await dracoShoe.transform(draco());
	writeAtomically(files.draco, await io.writeBinary(dracoShoe));
	const meshoptShoe = await io.read(shoe);
	await meshoptShoe.transform(meshopt({ encoder: MeshoptEncoder, level: "high" }));
	writeAtomically(files.meshopt, await io.writeBinary(meshoptShoe));
	writeAtomically(files.ktx2, await io.writeBinary(await posterDocument()));
	return files;
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
	const files = await compressModels(process.argv[2] ?? DEFAULT_FOLDER);
	for (const file of Object.values(files)) console.log(file);
}
