import { readdirSync, readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { DEFERRED_ROLES, firstTier } from "../../src/material/firstTier.js";
import { validateManifest } from "../../src/material/validateManifest.js";

// The first tier of a streamed material (issue 16) is a manifest the loader's own checks accept:
// the packed manifest as if packed without a residual, on the demo's real materials.
const manifests = readdirSync("public/materials").map((name) => [
	name,
	JSON.parse(readFileSync(`public/materials/${name}/manifest.json`, "utf8")),
]);

describe("firstTier", () => {
	it.each(manifests)("%s: defers the residual and LPCA files, and is a valid manifest", (name, manifest) => {
		const tier = firstTier(manifest);
		expect([...tier.deferred].sort()).toEqual(
			DEFERRED_ROLES.map((r) => manifest.textures[r]?.file)
				.filter(Boolean)
				.sort(),
		);
		expect(() => validateManifest(tier.manifest, name)).not.toThrow();
		expect(tier.manifest.model.residual).toBe("none");
		expect(tier.manifest.model.lpcaComponents).toBe(0);
		expect(tier.manifest.levels?.every((l) => l.lpcaComponents === 0) ?? true).toBe(true);
		expect(tier.manifest.files.map((f) => f.path)).not.toContain("residual.ktx2");
		// The first tier is a small part of the material: the residual is most of its bytes.
		const bytes = (m) => m.files.reduce((sum, f) => sum + f.bytes, 0);
		expect(bytes(tier.manifest) / bytes(manifest)).toBeLessThan(0.15);
		expect(manifest.model.residual).not.toBe("none"); // the input is untouched
	});

	it("is null for a material packed without a residual (its own first tier)", () => {
		const [, manifest] = manifests[0];
		const { manifest: lobesOnly } = firstTier(manifest);
		expect(firstTier(lobesOnly)).toBeNull();
	});
});
