import { cpSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { createServer } from "node:http";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { hashAssetNames, hashedName, hashMaterialFolder } from "../../scripts/build/hashAssetNames.js";
import { SPMMLoader } from "../../src/material/SPMMLoader.js";
import { validateManifest } from "../../src/material/validateManifest.js";

// Content-hashed names for the build's data (issue 16), on a copy of the real public/ folder:
// every file a manifest lists gets its SHA-256 in its name, the manifests and scenes are rewritten
// to match, and the loader reads the renamed material as it read the original.
let out;
beforeAll(() => {
	out = mkdtempSync(join(tmpdir(), "spmm-hash-"));
	for (const folder of ["materials", "models", "scenes"])
		cpSync(join("public", folder), join(out, folder), { recursive: true });
});
afterAll(() => rmSync(out, { recursive: true, force: true }));

describe("hashedName", () => {
	it("puts 16 hex digits of the SHA-256 before the extension", () => {
		expect(
			hashedName("residual.ktx2", "373a1336293212b2e26591e88f55db67b5d859d8a618e2d0bc4e2a1540a2e11e"),
		).toBe("residual.373a1336293212b2.ktx2");
		expect(() => hashedName("a.ktx2", "nope")).toThrow("nope is not a SHA-256 in hex");
	});
});

describe("hashAssetNames on the demo's data", () => {
	let server;
	let base;
	beforeAll(async () => {
		const counts = hashAssetNames(out);
		expect(counts.models).toBe(4);
		expect(counts.materials).toBeGreaterThan(20);
		server = createServer((request, response) => {
			try {
				response
					.writeHead(200)
					.end(readFileSync(join(out, decodeURIComponent(new URL(request.url, "http://x").pathname))));
			} catch {
				response.writeHead(404).end();
			}
		});
		await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
		base = `http://127.0.0.1:${server.address().port}`;
	});
	afterAll(() => server?.close());

	it("renames every listed file but the preview, and the manifest names them", () => {
		const folder = join(out, "materials", "denim");
		const manifest = validateManifest(
			JSON.parse(readFileSync(join(folder, "manifest.json"), "utf8")),
			"denim",
		);
		const files = readdirSync(folder).sort();
		for (const entry of manifest.files) {
			expect(files).toContain(entry.path);
			if (entry.path !== "preview.png") expect(entry.path).toContain(`.${entry.sha256.slice(0, 16)}.`);
		}
		expect(files).toHaveLength(manifest.files.length + 1); // and the manifest itself
		expect(manifest.textures.residual.file).toBe("residual.373a1336293212b2.ktx2");
		expect(manifest.directions.light).toMatch(/^directions\.[0-9a-f]{16}\.json$/);
	});

	it("rewrites the scenes' model URLs to the hashed models", () => {
		const scene = JSON.parse(readFileSync(join(out, "scenes", "demo.json"), "utf8"));
		expect(scene.models[0].url).toMatch(/^\.\.\/models\/shoe\.[0-9a-f]{16}\.glb$/);
		expect(readdirSync(join(out, "models"))).toContain(scene.models[0].url.slice("../models/".length));
	});

	it("gives a material the loader reads whole, both tiers", async () => {
		const { first, full } = new SPMMLoader().stream(`${base}/materials/denim/manifest.json`);
		(await first).dispose();
		const asset = await full;
		expect(Object.keys(asset.textures).sort()).toEqual(["lobeTable", "lobes", "lpca", "residual", "texels"]);
		asset.dispose();
	});

	it("refuses a file whose bytes do not match the manifest, naming it", () => {
		const folder = mkdtempSync(join(tmpdir(), "spmm-hash-bad-"));
		cpSync(join("public", "materials", "leather"), folder, { recursive: true });
		writeFileSync(join(folder, "lobes.ktx2"), "not the lobes");
		expect(() => hashMaterialFolder(folder)).toThrow(/lobes\.ktx2: SHA-256 [0-9a-f]{64}, the manifest lists/);
		rmSync(folder, { recursive: true, force: true });
	});
});
