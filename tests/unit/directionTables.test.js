import { execFileSync } from "node:child_process";
import { readFileSync } from "node:fs";
import { beforeAll, describe, expect, it } from "vitest";
import {
	DIRECTIONS_VERSION,
	directionTables,
	insideRadius2,
	TABLE_WIDTH,
} from "../../src/material/directionTables.js";
import {
	directionDefines,
	directionTexture,
	directionUniforms,
	TriangleLookup,
} from "../../src/material/directionTexture.js";

// Direction-set documents as the Python tool writes them (tests/e2e/lookup_reference.py).
let documents;
beforeAll(() => {
	const out = execFileSync(".venv/bin/python", ["tests/e2e/lookup_reference.py", "documents"], {
		encoding: "utf8",
		maxBuffer: 64 << 20,
	});
	documents = JSON.parse(out);
});
const doc = (name = "ubo2003") => structuredClone(documents[name]);

/** Texel i, channel c of a table, addressed as shaders/direction_weights.glsl does. */
const at = (t, i, c = 0) => t.data[((i >> 8) * TABLE_WIDTH + (i & 255)) * 4 + c];
const scalar = (t, base, j) => at(t, base + (j >> 2), j & 3);

describe("directionTables", () => {
	it("lays out the Bonn set in one table, in the sections the shader reads", () => {
		const d = doc();
		const t = directionTables(d, "d.json");
		expect([t.count, t.triangleCount, t.hullCount]).toEqual([81, 136, 24]);
		expect(t.shape).toEqual([24, 48, 7]); // grid resolution, map resolution, map candidates
		const [hull, offsets, lists, map] = t.sections;
		expect(hull).toBe(4 * 136);
		expect(offsets).toBe(hull + 24);
		expect(lists).toBe(offsets + Math.ceil((24 * 24 + 1) / 4));
		expect(map).toBe(lists + Math.ceil(d.grid.triangles.length / 4));
		expect(t.width).toBe(256);
		expect(t.height).toBe(Math.ceil((map + 48 * 48 * 2) / 256));
		expect(t.data.length).toBe(t.width * t.height * 4);
		// Triangle 5: its 16 floats (Silva et al. 2012, section 3.1) in texels 20..23.
		for (let k = 0; k < 16; k++) expect(at(t, 20 + (k >> 2), k & 3)).toBe(Math.fround(d.triangles[80 + k]));
		expect([0, 1, 2, 3].map((c) => at(t, hull + 3, c))).toEqual([...d.hull.slice(9, 12).map(Math.fround), 0]);
		expect(at(t, hull, 3)).toBeGreaterThan(0.9); // the inside circle's squared radius (next test)
		for (let c = 0; c <= 24 * 24; c++) expect(scalar(t, offsets, c)).toBe(d.grid.offsets[c]);
		expect(d.grid.triangles.map((_, k) => scalar(t, lists, k))).toEqual(d.grid.triangles);
		// Map cell c: its list, then -1, in (7 + 3) / 4 = 2 texels.
		for (let c = 0; c < 48 * 48; c++) {
			const list = d.map.triangles.slice(d.map.offsets[c], d.map.offsets[c + 1]);
			const slots = Array.from({ length: 8 }, (_, k) => scalar(t, map + c * 2, k));
			expect(slots).toEqual([...list, ...Array(8 - list.length).fill(-1)]);
		}
	});

	it("stores the hull's inside circle in the first edge's w: inside it every gauge is ≤ 1, and it is tight", () => {
		for (const name of ["ubo2003", "ubo2014"]) {
			const d = doc(name);
			const t = directionTables(d, "d.json");
			const r2 = at(t, t.sections[0], 3);
			expect(r2).toBe(Math.fround(insideRadius2(d.hull)));
			// hull_gauge (shaders/interpolation.glsl) in float32, at 3600 points on the circle.
			const f = Math.fround;
			let worst = 0;
			for (let k = 0; k < 3600; k++) {
				const a = (2 * Math.PI * k) / 3600;
				const [px, py] = [f(Math.sqrt(r2) * Math.cos(a)), f(Math.sqrt(r2) * Math.sin(a))];
				for (let e = 0; e < t.hullCount; e++) {
					const [nx, ny, dd] = [0, 1, 2].map((c) => at(t, t.sections[0] + e, c));
					worst = Math.max(worst, f(f(f(nx * px) + f(ny * py)) / dd));
				}
			}
			expect(worst).toBeLessThanOrEqual(1); // the shader may skip the edges here
			expect(worst).toBeGreaterThan(0.999); // and the circle is no smaller than it must be
		}
	});

	it("lays out the UBO2014 set (151 directions) and builds its texture, uniforms and defines", () => {
		const t = directionTables(doc("ubo2014"), "d.json");
		expect([t.count, t.triangleCount, t.shape]).toEqual([151, 276, [34, 68, 9]]);
		const bonn = directionTables(doc(), "d.json");
		const texture = directionTexture(t);
		expect([texture.image.width, texture.image.height]).toEqual([256, t.height]);
		expect(directionUniforms("spmmView", t, texture)).toEqual({
			spmmViewTable: { value: texture },
			spmmViewSections: { value: t.sections },
			spmmViewShape: { value: [34, 68, 9] },
		});
		expect(directionDefines([bonn, t])).toEqual({ SPMM_TRIANGLE_LOOKUP: 2, SPMM_MAP_CANDIDATES: 9 });
		expect(directionDefines([bonn], TriangleLookup.grid).SPMM_TRIANGLE_LOOKUP).toBe(1);
	});

	it("uses the table width the shader addresses", () => {
		const glsl = readFileSync("shaders/interpolation.glsl", "utf8");
		expect(glsl).toContain("ivec2((i) & 255, (i) >> 8)");
		expect(TABLE_WIDTH).toBe(256);
		expect(DIRECTIONS_VERSION).toBe(2);
	});

	it.each([
		[
			"version 1",
			(d) => (d.version = 1),
			"field version: direction-set version 1 is not supported; this viewer reads version 2",
		],
		["no grid", (d) => delete d.grid, 'field (root): Instance does not have required property "grid"'],
		["a fractional list entry", (d) => (d.grid.triangles[3] = 1.5), "field grid/triangles/3"],
		["an unknown grid field", (d) => (d.grid.extra = 1), "field grid"],
		["no map candidates", (d) => delete d.map.candidates, "field map"],
		["a triangle count that is not whole", (d) => d.triangles.pop(), "field triangles or hull"],
		[
			"a direction that does not exist",
			(d) => (d.triangles[16 + 11] = 81),
			"field triangles/1 refers to direction 81 of 81",
		],
		[
			"a hull edge that excludes the normal",
			(d) => (d.hull[5] = -0.1),
			"field hull/1 does not keep the normal",
		],
		[
			"too few grid offsets",
			(d) => d.grid.offsets.pop(),
			"field grid/offsets has 576 entries; resolution 24 needs 577",
		],
		["offsets that fall", (d) => (d.grid.offsets[5] = 10 ** 6), "field grid/offsets must rise from 0"],
		["offsets that stop short", (d) => d.map.triangles.push(0), "field map/offsets must rise from 0"],
		[
			"a triangle that does not exist",
			(d) => (d.map.triangles[0] = 136),
			"field map/triangles/0 refers to triangle 136 of 136",
		],
		[
			"a list out of order",
			(d) => swapFirstPair(d.grid),
			/field grid\/triangles\/\d+ is not above the id before it/,
		],
		[
			"a wrong worst case",
			(d) => (d.map.candidates = 8),
			"field map/candidates is 8, but the longest list of the map holds 7",
		],
	])("refuses %s, naming the file and the field", (_, mutate, message) => {
		const d = doc();
		mutate(d);
		const expected = typeof message === "string" ? `d.json: ${message}` : message;
		expect(() => directionTables(d, "d.json")).toThrow(expected);
	});
});

function swapFirstPair(cells) {
	const c = cells.offsets.findIndex((o, i) => cells.offsets[i + 1] - o >= 2);
	const k = cells.offsets[c];
	[cells.triangles[k], cells.triangles[k + 1]] = [cells.triangles[k + 1], cells.triangles[k]];
}
