import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { compressModels } from "../../scripts/models/compressModels.mjs";
import { gltfExtensionsUsed } from "../../src/viewer/gltfExtensionsUsed.js";

// The extensions a model declares, read before parsing (issue 17: a decoder is fetched only for a
// model that needs it), on the demo shoe and the compressed copies scripts/models/compressModels.mjs
// writes; anything unreadable is [] (GLTFLoader then names what is wrong).
const bytes = (file) => new Uint8Array(readFileSync(file)).buffer; // a copy: Buffers share a pool

describe("gltfExtensionsUsed", () => {
	let folder;
	let files;
	beforeAll(async () => {
		folder = mkdtempSync(join(tmpdir(), "spmm-decoders-"));
		files = await compressModels(folder);
	}, 60_000);
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	it("reads a GLB's JSON chunk", () => {
		expect(gltfExtensionsUsed(bytes("public/models/shoe.glb"))).toEqual([]);
		expect(gltfExtensionsUsed(bytes(files.draco))).toEqual(["KHR_draco_mesh_compression"]);
		expect(gltfExtensionsUsed(bytes(files.meshopt)).sort()).toEqual([
			"EXT_meshopt_compression",
			"KHR_mesh_quantization",
		]);
		expect(gltfExtensionsUsed(bytes(files.ktx2))).toEqual(["KHR_texture_basisu"]);
	});

	it("reads glTF JSON as text, as bytes and as an object", () => {
		const json = { asset: { version: "2.0" }, extensionsUsed: ["EXT_meshopt_compression"] };
		const text = JSON.stringify(json);
		expect(gltfExtensionsUsed(text)).toEqual(["EXT_meshopt_compression"]);
		expect(gltfExtensionsUsed(new TextEncoder().encode(text).buffer)).toEqual(["EXT_meshopt_compression"]);
		expect(gltfExtensionsUsed(json)).toEqual(["EXT_meshopt_compression"]);
		expect(gltfExtensionsUsed({ asset: { version: "2.0" } })).toEqual([]);
		expect(gltfExtensionsUsed({ extensionsUsed: "KHR_draco_mesh_compression" })).toEqual([]);
		expect(gltfExtensionsUsed({ extensionsUsed: ["KHR_draco_mesh_compression", 7] })).toEqual([
			"KHR_draco_mesh_compression",
		]);
	});

	it("is [] for what is not glTF: truncated, a wrong first chunk, not JSON, nothing", () => {
		const glb = new Uint8Array(bytes(files.draco));
		expect(gltfExtensionsUsed(glb.slice(0, 16).buffer)).toEqual([]); // header, no chunk
		expect(gltfExtensionsUsed(glb.slice(0, 40).buffer)).toEqual([]); // chunk longer than the file
		const wrongChunk = glb.slice();
		wrongChunk[16] = 0x42; // "BSON"
		expect(gltfExtensionsUsed(wrongChunk.buffer)).toEqual([]);
		expect(gltfExtensionsUsed(new Uint8Array([1, 2, 3, 250]).buffer)).toEqual([]);
		expect(gltfExtensionsUsed("{ not json")).toEqual([]);
		expect(gltfExtensionsUsed(new ArrayBuffer(0))).toEqual([]);
		expect(gltfExtensionsUsed(null)).toEqual([]);
		expect(gltfExtensionsUsed(undefined)).toEqual([]);
	});
});
