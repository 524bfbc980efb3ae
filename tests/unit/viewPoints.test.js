import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { FloatType, NearestFilter, RGFormat } from "three";
import { beforeAll, describe, expect, it } from "vitest";
import { directionTables } from "../../src/material/directionTables.js";
import { POINTS_WIDTH, viewPoints, viewPointsTexture } from "../../src/material/viewPoints.js";

// The view directions' (x, y) of relief method reprojection (issue 14) against the unit vectors
// the tool reads from the same documents (spmm.io.directions_file.parse_directions) and what
// spmm eval's reprojection reads (spmm.core.reprojection.view_points): the Bonn sets as
// tests/e2e/lookup_reference.py writes them, a packed demo material's view set, and a wide set.
const PARSE = `
import json, sys
from spmm.core.reprojection import view_points
from spmm.io.directions_file import parse_directions
out = {}
for k, d in json.load(sys.stdin).items():
    dirs, tri = parse_directions(json.dumps(d), k)
    out[k] = {"dirs": dirs.tolist(), "twin": view_points(tri).astype(float).tolist()}
print(json.dumps(out))
`;
let documents;
let vectors;
beforeAll(() => {
	documents = JSON.parse(
		execFileSync(".venv/bin/python", ["tests/e2e/lookup_reference.py", "documents"], {
			encoding: "utf8",
			maxBuffer: 64 << 20,
		}),
	);
	const manifest = JSON.parse(readFileSync("public/materials/corduroy/manifest.json", "utf8"));
	documents.corduroy = JSON.parse(
		readFileSync(`public/materials/corduroy/${manifest.directions.view}`, "utf8"),
	);
	// A set wider than one row: the Bonn angles three times, φ turned so that none repeats.
	documents.wide = structuredClone(documents.ubo2003);
	documents.wide.anglesDeg = [0, 1, 2].flatMap((k) =>
		documents.ubo2003.anglesDeg.map(([t, p]) => [t, p + k]),
	);
	vectors = JSON.parse(
		execFileSync(".venv/bin/python", ["-c", PARSE], {
			input: JSON.stringify(documents),
			encoding: "utf8",
			maxBuffer: 64 << 20,
			env: { ...process.env, PYTHONPATH: "tools" },
		}),
	);
});

/** Texel i's (x, y), addressed as shaders/reprojection.glsl does: (i % 256, i / 256). */
const texel = (p, i) => {
	const at = ((i >> 8) * p.width + (i & 255)) * 2;
	return [p.data[at], p.data[at + 1]];
};

describe("viewPoints", () => {
	it.each(["ubo2003", "ubo2014", "tiny", "corduroy", "wide"])(
		"holds the tool's unit vectors of set %s, texel i at (i mod 256, i div 256)",
		(name) => {
			const angles = documents[name].anglesDeg;
			const p = viewPoints(angles);
			const n = angles.length;
			expect(p.count).toBe(n);
			expect([p.width, p.height]).toEqual([Math.min(POINTS_WIDTH, n), Math.ceil(n / POINTS_WIDTH)]);
			expect(p.data.length).toBe(p.width * p.height * 2);
			for (let i = 0; i < n; i++) {
				const [x, y, z] = vectors[name].dirs[i];
				const [gx, gy] = texel(p, i);
				// float32 of the tool's value, bit for bit, as the numpy twin of the shader reads it.
				expect([gx, gy], `${name} ${i}`).toEqual([Math.fround(x), Math.fround(y)]);
				expect([gx, gy], `${name} ${i}`).toEqual(vectors[name].twin[i].slice(0, 2));
				// The shader's z: cos θ within float32 rounding of 1 − x² − y² (5 · 2⁻²⁴, halved by the root).
				const rz = Math.sqrt(Math.max(0, 1 - gx * gx - gy * gy));
				expect(Math.abs(rz - z), `${name} ${i}`).toBeLessThanOrEqual((5 * 2 ** -24) / Math.max(z, 2 ** -12));
			}
			expect([...p.data.slice(n * 2)].every((v) => v === 0)).toBe(true);
		},
	);

	it("is the points of every direction table, and the wide set takes two rows", () => {
		expect(directionTables(documents.ubo2003, "d.json").points).toEqual(
			viewPoints(documents.ubo2003.anglesDeg),
		);
		const wide = viewPoints(documents.wide.anglesDeg);
		expect([wide.count, wide.width, wide.height]).toEqual([243, 243, 1]);
		const two = viewPoints([...documents.wide.anglesDeg, ...documents.ubo2003.anglesDeg]);
		expect([two.count, two.width, two.height]).toEqual([324, 256, 2]);
		// Direction 300 is Bonn direction 300 - 243 = 57, at texel (44, 1).
		expect([two.data[(256 + 44) * 2], two.data[(256 + 44) * 2 + 1]]).toEqual(
			texel(viewPoints(documents.ubo2003.anglesDeg), 57),
		);
	});

	it("makes an RG32F texture, nearest, without mipmaps", () => {
		const p = viewPoints(documents.ubo2014.anglesDeg);
		const t = viewPointsTexture(p);
		expect([t.format, t.type, t.minFilter, t.magFilter, t.generateMipmaps]).toEqual([
			RGFormat,
			FloatType,
			NearestFilter,
			NearestFilter,
			false,
		]);
		expect([t.image.width, t.image.height, t.image.data]).toEqual([151, 1, p.data]);
	});
});
