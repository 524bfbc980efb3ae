import { execFileSync } from "node:child_process";
import { cpSync, mkdtempSync, readdirSync, readFileSync, rmSync } from "node:fs";
import { createServer } from "node:http";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { DataArrayTexture, DataTexture, DataUtils } from "three";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { decodeTexture } from "../../src/material/decodeTexture.js";
import { SPMMLoader } from "../../src/material/SPMMLoader.js";

// The loader's pure parse step under Node, on real files packed by the Python tool: every
// container gives the same texels, and every malformed input gives an error naming the file.
let root;
let server;
let base;
const requests = []; // every path the server was asked for, in order

function folder(name) {
	const dir = join(root, name);
	const buffers = {};
	for (const file of readdirSync(dir)) {
		const bytes = readFileSync(join(dir, file));
		buffers[file] = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
	}
	return { manifest: JSON.parse(new TextDecoder().decode(buffers["manifest.json"])), buffers };
}

const parse = ({ manifest, buffers }) => new SPMMLoader().parse(manifest, buffers, "m/manifest.json");

beforeAll(() => {
	root = mkdtempSync(join(tmpdir(), "spmm-loader-"));
	execFileSync(".venv/bin/python", ["tests/unit/fixtures/make_materials.py", root]);
	// The ktx2 material without its residual file on the server (the streaming test).
	cpSync(join(root, "ktx2"), join(root, "broken-residual"), { recursive: true });
	rmSync(join(root, "broken-residual", "residual.ktx2"));
	server = createServer((request, response) => {
		requests.push(new URL(request.url, "http://x").pathname);
		try {
			const body = readFileSync(join(root, decodeURIComponent(new URL(request.url, "http://x").pathname)));
			response.writeHead(200).end(body);
		} catch {
			response.writeHead(404, "Not Found").end();
		}
	});
	return new Promise((resolve) =>
		server.listen(0, "127.0.0.1", () => {
			base = `http://127.0.0.1:${server.address().port}`;
			resolve();
		}),
	);
}, 120_000); // the Python tool packs the fixtures: seconds, more when the CPUs are shared
afterAll(() => {
	server?.close();
	if (root) rmSync(root, { recursive: true, force: true });
});

describe("SPMMLoader", () => {
	it("parses a packed material into integer, half and array textures", async () => {
		const asset = await parse(folder("ktx2"));
		const { texels, lobes, lobeTable, residual, lpca } = asset.textures;
		expect(texels).toBeInstanceOf(DataTexture);
		expect(texels.internalFormat).toBe("RG8UI");
		expect(lobes).toBeInstanceOf(DataArrayTexture);
		expect([lobes.image.width, lobes.image.height, lobes.image.depth]).toEqual([6, 6, 3]);
		expect(lobes.internalFormat).toBe("RGBA16UI");
		expect(lobeTable.internalFormat).toBe("RGBA16F");
		expect(residual.internalFormat).toBe("RGB16F");
		expect([residual.image.width, residual.image.height, residual.image.depth]).toEqual([81, 81, 2 * 3]);
		expect(lpca.image.depth).toBe(1);
		asset.dispose();
	});

	it("reads the same texels from KTX2, zstd-supercompressed KTX2 and 16-bit PNG", async () => {
		const decoded = {};
		for (const name of ["ktx2", "zstd", "png"]) {
			const { manifest, buffers } = folder(name);
			decoded[name] = {};
			for (const [role, spec] of Object.entries(manifest.textures)) {
				decoded[name][role] = await decodeTexture(spec, buffers[spec.file]);
			}
		}
		for (const role of Object.keys(decoded.ktx2)) {
			expect(decoded.zstd[role].data).toEqual(decoded.ktx2[role].data);
			expect(decoded.png[role].data).toEqual(decoded.ktx2[role].data);
			expect(decoded.png[role].data.constructor).toBe(decoded.ktx2[role].data.constructor);
		}
	}, 30_000); // deep comparisons of every texel of three packings: seconds when the CPUs are shared

	it("fetches over HTTP, checks every file and reports progress", async () => {
		const progress = [];
		const asset = await new SPMMLoader().loadAsync(`${base}/png/manifest.json`, (p) => progress.push(p));
		expect(progress.at(-1).loaded).toBe(progress.at(-1).total);
		asset.dispose();
		await expect(new SPMMLoader().loadAsync(`${base}/nope/manifest.json`)).rejects.toThrow(
			`SPMMLoader: ${base}/nope/manifest.json: HTTP 404 Not Found`,
		);
	});

	it("streams a material in two tiers: every lobe first, the residual after the gate", async () => {
		requests.length = 0;
		let openGate;
		const gate = new Promise((resolve) => {
			openGate = resolve;
		});
		const progress = [];
		const { first, full } = new SPMMLoader().stream(`${base}/ktx2/manifest.json`, {
			gate,
			onProgress: (p) => progress.push(p),
		});
		const preview = await first;
		expect(preview.tier).toBe("first");
		expect(Object.keys(preview.textures).sort()).toEqual(["lobeTable", "lobes", "texels"]);
		expect(preview.manifest.model).toMatchObject({ residual: "none", lpcaComponents: 0 });
		await new Promise((resolve) => setTimeout(resolve, 50));
		expect(requests.some((r) => /residual|lpca/.test(r))).toBe(false); // held by the gate
		openGate();
		const asset = await full;
		expect(asset.tier).toBe("full");
		expect(Object.keys(asset.textures).sort()).toEqual(["lobeTable", "lobes", "lpca", "residual", "texels"]);
		expect(requests.filter((r) => /residual|lpca/.test(r)).length).toBe(2);
		// One figure over both tiers' bytes, never down, ending at the whole material's.
		const total = asset.manifest.files
			.filter((f) => f.path !== "preview.png")
			.reduce((a, f) => a + f.bytes, 0);
		expect(new Set(progress.map((p) => p.total))).toEqual(new Set([total]));
		for (let i = 1; i < progress.length; i++)
			expect(progress[i].loaded).toBeGreaterThan(progress[i - 1].loaded);
		expect(progress.at(-1).loaded).toBe(total);
		expect(asset.fetchedBytes).toBeGreaterThan(preview.fetchedBytes);
		preview.dispose();
		asset.dispose();
	});

	it("gives one tier for tiers: false, and a failed residual rejects only the full tier", async () => {
		const { first, full } = new SPMMLoader().stream(`${base}/png/manifest.json`, { tiers: false });
		expect(await first).toBe(await full);
		(await full).dispose();
		// A residual that is not there: the first tier still comes, the full one names the file.
		const broken = new SPMMLoader().stream(`${base}/broken-residual/manifest.json`);
		(await broken.first).dispose();
		await expect(broken.full).rejects.toThrow(/residual\.ktx2: HTTP 404/);
	});

	const cases = [
		["an old version", (m) => (m.manifest.version = 1), "m/manifest.json: field version: 1 is not supported"],
		[
			"a future version",
			(m) => (m.manifest.version = 3),
			"field version: 3 is not supported; this viewer reads version 2",
		],
		[
			"a missing field",
			(m) => delete m.manifest.model.maxLobes,
			'Instance does not have required property "maxLobes"',
		],
		["a missing texture", (m) => delete m.manifest.textures.lobes, 'does not have required property "lobes"'],
		[
			"a wrong texture width",
			(m) => (m.manifest.textures.texels.width = 7),
			"texels.ktx2: a 6×6 texture with 0 layers, the manifest says 7×6",
		],
		[
			"wrong layers",
			(m) => (m.manifest.textures.lobes.layers = 2),
			"lobes.ktx2: a 6×6 texture with 3 layers",
		],
		[
			"a wrong format",
			(m) => (m.manifest.textures.lpca.format = "rgb16f"),
			"lpca.ktx2: vkFormat 97, the manifest says rgb16f",
		],
		[
			"a residual the model lacks",
			(m) => (m.manifest.model.residual = "none"),
			"residual.ktx2: present, but the model",
		],
		[
			"LPCA components the files lack",
			(m) => {
				delete m.manifest.levels; // the one-level form: the model's K sets the residual layers
				m.manifest.model.lpcaComponents = 5;
			},
			"residual.ktx2: 81×81 with 6 layers, expected 81×81 with 12",
		],
		[
			"LPCA components the files lack, with levels",
			(m) => (m.manifest.levels[0].lpcaComponents = 5),
			"m/manifest.json: field levels/0/lpcaComponents: 5, the model's is 2",
		],
		[
			"more lobes than packed",
			(m) => {
				delete m.manifest.levels;
				m.manifest.model.maxLobes = 4;
			},
			"lobes.ktx2: 6×6 with 3 layers, expected 6×6 with 4",
		],
		["a smaller lobe table", (m) => (m.manifest.model.lobeTableSize = 3), "lobes.ktx2: slot"],
		[
			"a truncated file",
			(m) => (m.buffers["lobes.ktx2"] = m.buffers["lobes.ktx2"].slice(0, 200)),
			"lobes.ktx2: ",
		],
		[
			"a file that is not KTX2",
			(m) => (m.buffers["texels.ktx2"] = new ArrayBuffer(64)),
			"texels.ktx2: not a readable KTX2 file",
		],
		["an unknown lobe family", (m) => (m.manifest.model.families = ["phong"]), "field model/families/0"],
		[
			"a path outside the folder",
			(m) => (m.manifest.textures.texels.file = "../x.ktx2"),
			"field textures/texels/file",
		],
		[
			"broken direction JSON",
			(m) => (m.buffers["directions.json"] = new ArrayBuffer(3)),
			"directions.json: not valid JSON",
		],
	];
	it.each(cases)("refuses %s with an error that names the file or field", async (_, mutate, message) => {
		const m = folder("ktx2");
		mutate(m);
		await expect(parse(m)).rejects.toThrow(message);
		await expect(parse(m)).rejects.toThrow(/^SPMMLoader: /);
	});

	it("refuses a cluster id or lobe index out of range inside a texture", async () => {
		const m = folder("ktx2");
		const bytes = new Uint8Array(m.buffers["texels.ktx2"]);
		bytes[bytes.length - 2] = 9; // the last texel's cluster id, of 2 clusters
		await expect(parse(m)).rejects.toThrow("texels.ktx2: texel 35 has cluster 9 of 2");
	});
});

describe("SPMMLoader, relief (issue 14)", () => {
	it("parses the height as an R16F texture and the horizon map as two RGBA16F layers", async () => {
		const asset = await parse(folder("relief"));
		const { height, horizon } = asset.textures;
		expect(height).toBeInstanceOf(DataTexture);
		expect(height.internalFormat).toBe("R16F");
		expect([height.image.width, height.image.height]).toEqual([6, 6]);
		expect(horizon).toBeInstanceOf(DataArrayTexture);
		expect(horizon.internalFormat).toBe("RGBA16F");
		expect([horizon.image.width, horizon.image.height, horizon.image.depth]).toEqual([6, 6, 2]);
		// heightMax is the packed heights' largest, and the lowest is 0 (the reference plane).
		const heights = Array.from(height.image.data, (h) => DataUtils.fromHalfFloat(h));
		expect(Math.max(...heights)).toBe(asset.manifest.relief.heightMax);
		expect(Math.min(...heights)).toBe(0);
		asset.dispose();
	});

	it("reads the same heights and horizon angles from KTX2 and 16-bit PNG", async () => {
		const decoded = {};
		for (const name of ["relief", "relief-png"]) {
			const { manifest, buffers } = folder(name);
			decoded[name] = {};
			for (const role of ["height", "horizon"]) {
				decoded[name][role] = await decodeTexture(
					manifest.textures[role],
					buffers[manifest.textures[role].file],
				);
			}
		}
		for (const role of ["height", "horizon"]) {
			expect(decoded["relief-png"][role].data).toEqual(decoded.relief[role].data);
		}
	});

	const halfAt = (m, file, texel, half) => {
		const bytes = new Uint8Array(m.buffers[file]);
		const level = Number(new DataView(m.buffers[file]).getBigUint64(LEVEL_OFFSET, true));
		bytes[level + 2 * texel] = half & 0xff;
		bytes[level + 2 * texel + 1] = half >> 8;
	};
	it.each([
		[
			"a height above relief.heightMax",
			(m) => (m.manifest.relief.heightMax = 1),
			"height.ktx2: texel (0, 0) has height",
		],
		[
			"a negative height",
			(m) => halfAt(m, "height.ktx2", 7, 0xbc00),
			"height.ktx2: texel (1, 1) has height -1",
		],
		["a NaN height", (m) => halfAt(m, "height.ktx2", 7, 0x7e00), "height.ktx2: texture height: value 7"],
		[
			"a NaN horizon angle",
			(m) => halfAt(m, "horizon.ktx2", 9, 0x7e00),
			"horizon.ktx2: texture horizon: value 9",
		],
		["the height without relief", (m) => delete m.manifest.relief, "field relief: missing"],
		[
			"the horizon without shadowing",
			(m) => (m.manifest.relief.shadowing = false),
			"field relief/shadowing: false",
		],
		["a height of another size", (m) => (m.manifest.textures.height.width = 5), "field textures/height: 5×6"],
	])("refuses %s with an error that names the file or field", async (_, mutate, message) => {
		const m = folder("relief");
		mutate(m);
		await expect(parse(m)).rejects.toThrow(message);
	});
});

// KTX2: a 12-byte identifier, a 68-byte header (width at 20, height at 24, layers at 32), then
// the level index: byteOffset, byteLength, uncompressedByteLength, each a uint64 (KTX 2.0, 3.9).
const LEVEL_OFFSET = 80;
const LEVEL_UNCOMPRESSED = 96;

describe("SPMMLoader limits", () => {
	it("refuses a zstd level that claims a huge size before decoding it", async () => {
		const m = folder("zstd");
		const view = new DataView(m.buffers["lobes.ktx2"]);
		view.setBigUint64(LEVEL_UNCOMPRESSED, 2n ** 31n, true); // 2 GiB from a file of a few kB
		const before = process.memoryUsage();
		await expect(parse(m)).rejects.toThrow(
			"lobes.ktx2: level 0 declares 2147483648 bytes uncompressed, the manifest's 6×6×3 rgba16ui needs 864",
		);
		const after = process.memoryUsage();
		expect(after.arrayBuffers - before.arrayBuffers).toBeLessThan(64 * 1024 * 1024);
		expect(after.rss - before.rss).toBeLessThan(256 * 1024 * 1024);
	});

	it("reports a corrupt zstd level by its declared size, not the decoder's heap", async () => {
		const m = folder("zstd");
		const bytes = new Uint8Array(m.buffers["lobes.ktx2"]);
		const view = new DataView(bytes.buffer);
		const start = Number(view.getBigUint64(LEVEL_OFFSET, true));
		bytes.fill(0xa5, start + 8, bytes.length); // the frame header stays, its blocks are noise
		const error = await parse(m).catch((e) => e);
		expect(error.message).toMatch(/lobes\.ktx2: corrupt zstd data/);
		for (const number of error.message.match(/\d{4,}/g) ?? []) expect(Number(number)).toBeLessThan(100_000);
	});

	it("refuses a texture entry larger than the viewer decodes, before decoding", async () => {
		const m = folder("ktx2");
		Object.assign(m.manifest.textures.lobes, { width: 8192, height: 8192, layers: 3 });
		await expect(parse(m)).rejects.toThrow(
			"lobes.ktx2: a 8192×8192 rgba16ui texture with 3 layers takes 1610612736 bytes, more than the 268435456",
		);
	});

	it("refuses a PNG whose header claims more pixels than its entry, before decoding", async () => {
		const m = folder("png");
		const file = m.manifest.textures.lobes.file;
		new DataView(m.buffers[file]).setUint32(20, 60000); // IHDR height
		await expect(parse(m)).rejects.toThrow(`${file}: its header says 6×60000 pixels`);
	});

	it.each([
		["lobeTable", "lobe-table.ktx2", 0x7e00, 5, "NaN"],
		["residual", "residual.ktx2", 0x7c00, 7, "Infinity"],
		["lpca", "lpca.ktx2", 0xfc00, 2, "-Infinity"],
	])(
		"refuses a %s holding a non-finite half, naming the file, texture and index",
		async (role, file, half, index, word) => {
			const m = folder("ktx2");
			expect(m.manifest.textures[role].file).toBe(file);
			const view = new DataView(m.buffers[file]);
			const start = Number(view.getBigUint64(LEVEL_OFFSET, true));
			view.setUint16(start + 2 * index, half, true);
			const channels = role === "residual" ? 3 : 4;
			await expect(parse(m)).rejects.toThrow(
				`${file}: texture ${role}: value ${index} (texel ${Math.floor(index / channels)}, channel ${index % channels}) is ${word}`,
			);
		},
	);

	it("fetches no more of a file than its manifest lists", async () => {
		const dir = join(root, "ktx2");
		const listed = JSON.parse(readFileSync(join(dir, "manifest.json"), "utf8"));
		const entry = listed.files.find((f) => f.path === "lobes.ktx2");
		entry.bytes -= 100;
		const { writeFileSync, cpSync } = await import("node:fs");
		cpSync(dir, join(root, "short"), { recursive: true });
		writeFileSync(join(root, "short", "manifest.json"), JSON.stringify(listed));
		await expect(new SPMMLoader().loadAsync(`${base}/short/manifest.json`)).rejects.toThrow(
			`SPMMLoader: ${base}/short/lobes.ktx2: larger than ${entry.bytes} bytes`,
		);
	});
});
