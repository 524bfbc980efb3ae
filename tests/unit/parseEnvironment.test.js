import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import {
	ClampToEdgeWrapping,
	EquirectangularReflectionMapping,
	FloatType,
	LinearFilter,
	LinearSRGBColorSpace,
	RepeatWrapping,
	RGBAFormat,
} from "three";
import { EXRLoader } from "three/examples/jsm/loaders/EXRLoader.js";
import { afterAll, afterEach, beforeAll, beforeEach, describe, expect, it, vi } from "vitest";
import { environmentTexture } from "../../src/environment/environmentTexture.js";
import {
	loadExrDecoder,
	MAX_ENVIRONMENT_HEIGHT,
	MAX_ENVIRONMENT_WIDTH,
	MIN_ENVIRONMENT_HEIGHT,
	MIN_ENVIRONMENT_WIDTH,
	parseEnvironment,
} from "../../src/environment/parseEnvironment.js";

// Environment files (issue 15) written by OpenImageIO, as the tool and other programs write
// them, parsed by parseEnvironment: the same pattern in every layout comes back the same, rows
// from the top; every bad input is refused by name and nothing reaches the console.
const MAKE = `
import sys
from pathlib import Path
import numpy as np
import OpenImageIO as oiio
from spmm.core.studio_environment import studio_environment
from spmm.io.environment_io import write_environment

out = Path(sys.argv[1])
h, w = 32, 64
r, c, k = np.arange(h)[:, None, None], np.arange(w)[None, :, None], np.arange(3)[None, None, :]
pattern = (0.1 + 0.02 * r + 0.01 * c + 0.05 * k + 0.3 * (c % 5 == 0) * (k == 1)).astype(np.float32)
pattern[1, 2] = [50, 40, 30]  # the bright texel: column 2, row 1 from the top
pattern.tofile(out / "pattern.f32")
write_environment(out / "pattern.hdr", pattern)
write_environment(out / "pattern.exr", pattern)  # half, zip

def exr(name, rgb, pixel_type="float", compression="none", **attributes):
    spec = oiio.ImageSpec(rgb.shape[1], rgb.shape[0], rgb.shape[2], pixel_type)
    spec.attribute("compression", compression)
    for key, value in attributes.items():
        spec.attribute(key, *value) if isinstance(value, tuple) else spec.attribute(key, value)
    if name.endswith("tiled.exr"):
        spec.tile_width, spec.tile_height = 16, 16
    o = oiio.ImageOutput.create(str(out / name))
    assert o.open(str(out / name), spec) and o.write_image(rgb) and o.close(), oiio.geterror()

exr("pattern-float.exr", pattern)
exr("pattern-tiled.exr", pattern, "half", "zip")
exr("pattern-piz-decreasing.exr", pattern, "half", "piz", **{"openexr:lineOrder": "decreasingY"})
exr("pattern-rgba.exr", np.concatenate([pattern, np.full((h, w, 1), 0.25, np.float32)], axis=2))
matrix = (oiio.TypeDesc("matrix"), tuple(float(i == j) for i in range(4) for j in range(4)))
exr("pattern-matrix.exr", pattern, worldToCamera=matrix)  # m44f: EXRLoader warns and skips it
for name, (col, row, ch, value) in {
    "nan": (5, 3, 1, np.nan), "inf": (60, 31, 0, np.inf), "ninf": (0, 0, 2, -np.inf),
    "negative": (17, 9, 2, -0.5),
}.items():
    bad = pattern.copy()
    bad[row, col, ch] = value
    exr(f"{name}.exr", bad)
write_environment(out / "tiny.hdr", np.ones((1, 1, 3), np.float32))
write_environment(out / "tiny.exr", np.ones((1, 1, 3), np.float32))
write_environment(out / "wide.hdr", np.ones((16, 48, 3), np.float32))
write_environment(out / "wide.exr", np.ones((16, 48, 3), np.float32))
studio_environment(1024).tofile(out / "studio.f32")
`;

const STUDIO = "src/environment/studio.hdr";
let dir;
let pattern; // Float32Array 32 × 64 × 3, rows from the top, as OpenImageIO wrote it

const read = (name) => new Uint8Array(readFileSync(join(dir, name)));
const ascii = (text) => new TextEncoder().encode(text);

beforeAll(async () => {
	await loadExrDecoder(); // the viewer fetches it on demand (prepareEnvironment); here, once
	dir = mkdtempSync(join(tmpdir(), "spmm-env-"));
	execFileSync(".venv/bin/python", ["-c", MAKE, dir], {
		env: { ...process.env, PYTHONPATH: "tools" },
		stdio: ["ignore", "ignore", "inherit"],
	});
	pattern = new Float32Array(read("pattern.f32").buffer);
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

// Nothing a test parses may reach the console (the e2e tests fail on any console error).
const CONSOLE = ["error", "warn", "log"];
let spies;
beforeEach(() => {
	spies = CONSOLE.map((name) => vi.spyOn(console, name).mockImplementation(() => {}));
});
afterEach(() => {
	spies.forEach((spy, i) => {
		expect(spy, `console.${CONSOLE[i]}`).not.toHaveBeenCalled();
		spy.mockRestore();
	});
});

/** Expects parseEnvironment to throw an Error whose message starts with `where: ` and matches. */
function refuse(bytes, where, message) {
	let error;
	try {
		parseEnvironment(bytes, where);
	} catch (e) {
		error = e;
	}
	expect(error, `${where} was not refused`).toBeInstanceOf(Error);
	expect(error.message.startsWith(`${where}: `), error.message).toBe(true);
	if (message instanceof RegExp) expect(error.message).toMatch(message);
	else expect(error.message).toContain(message);
}

/** A flat (not run-length encoded) RGBE file: texel t is ((t, 2t, 3t) mod 256 + 1, exponent 129). */
function flatRgbe(width, height) {
	const header = ascii(`#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y ${height} +X ${width}\n`);
	const bytes = new Uint8Array(header.length + width * height * 4);
	bytes.set(header);
	for (let t = 0; t < width * height; t++) {
		bytes.set([(t % 256) + 1, ((2 * t) % 256) + 1, ((3 * t) % 256) + 1, 129], header.length + t * 4);
	}
	return bytes;
}

/** Largest |map − reference| over a texel's channels, relative to the texel's largest channel. */
function worstError(map, reference) {
	let worst = 0;
	for (let t = 0; t < map.width * map.height; t++) {
		const ref = reference.subarray(t * 3, t * 3 + 3);
		const top = Math.max(...ref);
		for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(map.data[t * 4 + k] - ref[k]) / top);
	}
	return worst;
}

describe("parseEnvironment on good files", () => {
	// RGBE: an 8-bit mantissa of the largest channel, truncated by the writer and decoded as
	// m / 255 by three (Radiance decodes (m + 0.5) / 256): under 2⁻⁷ of it. Half: 2⁻¹¹ relative.
	it.each([
		["pattern.hdr", "hdr", 2 ** -7],
		["pattern.exr", "exr", 2 ** -11],
		["pattern-float.exr", "exr", 0],
		["pattern-tiled.exr", "exr", 2 ** -11],
		["pattern-piz-decreasing.exr", "exr", 2 ** -11],
		["pattern-rgba.exr", "exr", 0],
		["pattern-matrix.exr", "exr", 0],
	])("reads %s as the pattern, rows from the top, alpha 1", (name, format, bound) => {
		const map = parseEnvironment(read(name), name);
		expect([map.width, map.height, map.format]).toEqual([64, 32, format]);
		expect(map.data).toBeInstanceOf(Float32Array);
		expect(map.data.length).toBe(64 * 32 * 4);
		expect(worstError(map, pattern)).toBeLessThanOrEqual(bound);
		// The bright texel at column 2 of row 1 from the top, where OpenImageIO put it.
		const at = (1 * 64 + 2) * 4;
		expect(map.data[at]).toBeGreaterThan(49);
		const brightest = map.data.reduce((best, v, i) => (v > map.data[best] ? i : best), 0);
		expect(brightest).toBe(at);
		for (let i = 3; i < map.data.length; i += 4) if (map.data[i] !== 1) expect.fail(`alpha ${i}`);
	});

	it("keeps EXRLoader's warning about a skipped header attribute off the console", () => {
		const bytes = read("pattern-matrix.exr");
		const warn = spies[CONSOLE.indexOf("warn")];
		new EXRLoader().setDataType(FloatType).parse(bytes.slice().buffer); // three's own, directly
		expect(warn).toHaveBeenCalledWith(
			expect.stringContaining("Skipped unknown header attribute type 'm44f'"),
		);
		warn.mockClear();
		parseEnvironment(bytes, "pattern-matrix.exr");
	});

	it("gives the same data for the .hdr and the .exr of one pattern (within RGBE + half)", () => {
		const hdr = parseEnvironment(read("pattern.hdr"), "pattern.hdr");
		const exr = parseEnvironment(read("pattern.exr"), "pattern.exr");
		const asRgb = new Float32Array(64 * 32 * 3).map((_, i) => exr.data[Math.floor(i / 3) * 4 + (i % 3)]);
		expect(worstError(hdr, asRgb)).toBeLessThanOrEqual(2 ** -7 + 2 ** -10);
	});

	it("takes an ArrayBuffer and a Uint8Array view into a larger buffer", () => {
		const bytes = read("pattern.exr");
		const padded = new Uint8Array(bytes.length + 7);
		padded.set(bytes, 3);
		const a = parseEnvironment(bytes.slice().buffer, "a.exr");
		const b = parseEnvironment(padded.subarray(3, 3 + bytes.length), "b.exr");
		expect(b.data).toEqual(a.data);
	});

	it("reads flat (uncompressed) RGBE, and refuses it one texel short or long", () => {
		const flat = flatRgbe(16, 8);
		const map = parseEnvironment(flat, "flat.hdr");
		expect([map.width, map.height]).toEqual([16, 8]);
		// Texel t holds mantissas (t, 2t, 3t) % 256 + 1 with exponent 129: value m / 255 · 2.
		for (const t of [0, 17, 127]) {
			const m = [1, 2, 3].map((k) => ((k * t) % 256) + 1);
			expect([...map.data.subarray(t * 4, t * 4 + 4)]).toEqual([
				...m.map((v) => Math.fround((v * 2) / 255)),
				1,
			]);
		}
		refuse(
			flat.slice(0, -4),
			"flat.hdr",
			"Radiance pixel data is 508 bytes, not run-length encoded, and 16 × 8 uncompressed texels need 512 (truncated)",
		);
		const long = new Uint8Array(flat.length + 4);
		long.set(flat);
		refuse(long, "flat.hdr", "need 512 (bytes after the texels)");
	});

	it("reads the committed studio.hdr at 1024 × 512, as the tool makes it (rows from the top)", () => {
		const map = parseEnvironment(readFileSync(STUDIO), STUDIO);
		expect([map.width, map.height, map.format]).toEqual([1024, 512, "hdr"]);
		const studio = new Float32Array(read("studio.f32").buffer);
		expect(worstError(map, studio)).toBeLessThanOrEqual(2 ** -7);
		const rowMean = (r) => {
			const row = map.data.subarray(r * 4096, (r + 1) * 4096);
			return row.reduce((s, v, i) => (i % 4 === 3 ? s : s + v), 0) / 3072;
		};
		expect(rowMean(0)).toBeGreaterThan(10 * rowMean(511)); // softbox overhead, floor below
	});

	it("parses the 1024 × 512 studio.hdr in Node (median of 5 reported)", () => {
		const bytes = new Uint8Array(readFileSync(STUDIO));
		const times = [];
		for (let i = 0; i < 5; i++) {
			const start = performance.now();
			parseEnvironment(bytes, STUDIO);
			times.push(performance.now() - start);
		}
		times.sort((a, b) => a - b);
		process.stdout.write(`studio.hdr parse: median ${times[2].toFixed(1)} ms of 5\n`);
		expect(times[2]).toBeLessThan(2000);
	});

	it("exports the limits", () => {
		expect([MIN_ENVIRONMENT_WIDTH, MIN_ENVIRONMENT_HEIGHT]).toEqual([16, 8]);
		expect([MAX_ENVIRONMENT_WIDTH, MAX_ENVIRONMENT_HEIGHT]).toEqual([8192, 4096]);
	});
});

describe("parseEnvironment refuses bad input by name", () => {
	it("a text file, an empty file, a PNG: not an HDR or EXR file, saying what it starts with", () => {
		refuse(
			ascii("hello, world\n"),
			"notes.hdr",
			'not an HDR (Radiance) or EXR file: it starts with "hello, world\\n"',
		);
		refuse(new Uint8Array(0), "empty.exr", "not an HDR (Radiance) or EXR file: it is empty");
		const png = new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13]);
		refuse(png, "x.exr", "it starts with bytes 89 50 4e 47 0d 0a 1a 0a …");
	});

	it.each([0.5, 0.9, 0.99])("an HDR truncated at %s of its length", (fraction) => {
		const bytes = read("pattern.hdr");
		refuse(
			bytes.slice(0, Math.floor(bytes.length * fraction)),
			"cut.hdr",
			/cut.hdr: Radiance data truncated in scanline \d+ of 32/,
		);
	});

	it("an HDR truncated in its header, right after it, one byte short, or with a corrupt scanline", () => {
		const bytes = read("pattern.hdr");
		refuse(
			bytes.slice(0, 20),
			"cut.hdr",
			'Radiance header has no resolution line "-Y H +X W" (truncated header)',
		);
		const header = ascii("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 32 +X 64\n").length;
		refuse(
			bytes.slice(0, header),
			"cut.hdr",
			"Radiance pixel data is 0 bytes, not run-length encoded, and 64 × 32 uncompressed texels need 8192 (truncated)",
		);
		refuse(bytes.slice(0, -1), "cut.hdr", "Radiance data truncated in scanline 31 of 32");
		const corrupt = bytes.slice();
		corrupt[header + 4] = 0; // the first run's length
		refuse(corrupt, "bad.hdr", `Radiance scanline 0 has a bad run (length 0 at byte ${header + 4}; corrupt)`);
		corrupt.set([2, 2, 0, 63], header);
		refuse(corrupt, "bad.hdr", "Radiance scanline 0 does not start with a run-length marker for width 64");
	});

	it("an HDR in XYZE or another orientation, and one claiming more than the largest size", () => {
		const bytes = read("pattern.hdr");
		const text = new TextDecoder("latin1").decode(bytes);
		const swap = (from, to) => new Uint8Array([...text.replace(from, to)].map((c) => c.charCodeAt(0)));
		refuse(
			swap("32-bit_rle_rgbe", "32-bit_rle_xyze"),
			"xyz.hdr",
			"Radiance header has FORMAT=32-bit_rle_xyze; only 32-bit_rle_rgbe",
		);
		refuse(
			swap("-Y 32 +X 64", "+Y 32 +X 64"),
			"up.hdr",
			'Radiance resolution "+Y 32 +X 64" is not supported',
		);
		const huge = ascii("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8192 +X 16384\n\x02\x02\x40\x00");
		refuse(huge, "huge.hdr", "16384 × 8192 texels; the largest environment read is 8192 × 4096");
	});

	it.each([
		["the header", 100],
		["the offset table", 340],
		["the pixel data", -200],
		["the last byte", -1],
	])("an EXR truncated in %s", (_, at) => {
		for (const name of ["pattern.exr", "pattern-float.exr", "pattern-tiled.exr"]) {
			const bytes = read(name);
			refuse(
				bytes.slice(0, at < 0 ? bytes.length + at : at),
				name,
				/: (EXR header truncated at byte \d+|malformed or truncated EXR file \(.+\))$/,
			);
		}
	});

	it.each([
		["tiny.hdr", "1 × 1 texels; an environment needs at least 16 × 8 texels"],
		["tiny.exr", "1 × 1 texels; an environment needs at least 16 × 8 texels"],
		["wide.hdr", "48 × 16 texels; an equirectangular environment is twice as wide as high (2:1)"],
		["wide.exr", "48 × 16 texels; an equirectangular environment is twice as wide as high (2:1)"],
	])("%s: refused by its size", (name, message) => refuse(read(name), name, `${name}: ${message}`));

	it.each([
		["nan.exr", "texel (column 5, row 3 from the top) channel G is NaN"],
		["inf.exr", "texel (column 60, row 31 from the top) channel R is Infinity"],
		["ninf.exr", "texel (column 0, row 0 from the top) channel B is -Infinity"],
		["negative.exr", "texel (column 17, row 9 from the top) channel B is -0.5"],
	])("%s: the first bad texel named", (name, message) =>
		refuse(read(name), name, `${name}: ${message}; an environment's radiance is finite and ≥ 0`),
	);
});

describe("environmentTexture", () => {
	it("is a float RGBA equirectangular DataTexture sharing the map, row 0 uploaded to v = 1", () => {
		const map = parseEnvironment(read("pattern.hdr"), "pattern.hdr");
		const t = environmentTexture(map);
		expect(t.isDataTexture).toBe(true);
		expect(t.image).toEqual({ data: map.data, width: 64, height: 32 });
		expect(t.image.data).toBe(map.data);
		expect([t.format, t.type, t.mapping]).toEqual([RGBAFormat, FloatType, EquirectangularReflectionMapping]);
		expect([t.minFilter, t.magFilter, t.generateMipmaps]).toEqual([LinearFilter, LinearFilter, false]);
		expect([t.wrapS, t.wrapT]).toEqual([RepeatWrapping, ClampToEdgeWrapping]);
		expect(t.colorSpace).toBe(LinearSRGBColorSpace);
		// Rows are from the top; flipY puts the last one at v = 0, row 0 (the zenith) at v = 1.
		expect(t.flipY).toBe(true);
		expect(t.version).toBeGreaterThan(0); // needsUpdate
	});
});
