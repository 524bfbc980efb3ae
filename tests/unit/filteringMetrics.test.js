import { describe, expect, it } from "vitest";
import {
	coverageMask,
	displayImage,
	flicker,
	median,
	neutralToneMap,
	psnr,
	srgbEncode,
} from "../../bench/filtering/imageMetrics.js";

// The metrics of `npm run bench:filtering` (issue 13): the display transform matches three's
// shader chunks at known points, PSNR and flicker on images whose answers are known in closed form.
describe("filtering benchmark metrics", () => {
	it("tone maps as three's NeutralToneMapping: linear below the knee, 1 at infinity", () => {
		// below 0.08 the offset is x − 6.25x²: grey 0.05 maps to 6.25 · 0.05²
		expect(neutralToneMap(0.05, 0.05, 0.05)[0]).toBeCloseTo(6.25 * 0.05 ** 2, 12);
		// between the offset's end (0.08) and the knee (0.76 + 0.04) the map is x − 0.04
		expect(neutralToneMap(0.5, 0.5, 0.5)[1]).toBeCloseTo(0.46, 12);
		expect(neutralToneMap(1e9, 1e9, 1e9)[2]).toBeCloseTo(1, 6);
	});

	it("encodes sRGB at the segment boundary and the ends", () => {
		expect(srgbEncode(0)).toBe(0);
		expect(srgbEncode(1)).toBeCloseTo(1, 12);
		expect(srgbEncode(0.0031308)).toBeCloseTo(12.92 * 0.0031308, 12);
		expect(srgbEncode(2)).toBeCloseTo(1, 12); // clamped
	});

	it("gives PSNR 20 dB for an error of 0.1 everywhere, Infinity for equal images, and honours the mask", () => {
		const a = new Float32Array([0.5, 0.5, 0.5, 0.2, 0.2, 0.2]);
		const b = new Float32Array([0.6, 0.4, 0.6, 0.9, 0.9, 0.9]);
		expect(psnr(a, b, new Uint8Array([1, 0]))).toBeCloseTo(20, 4);
		expect(psnr(a, a)).toBe(Number.POSITIVE_INFINITY);
		expect(() => psnr(a, b, new Uint8Array([0, 0]))).toThrow(/no pixel/);
	});

	it("measures flicker as the mean absolute frame-to-frame difference", () => {
		const f = (v) => new Float32Array([v, v, v]);
		expect(flicker([f(0), f(0.25), f(0)])).toBeCloseTo(0.25, 12);
		expect(() => flicker([f(0)])).toThrow(/two frames/);
	});

	it("masks by alpha and converts a linear image to display values", () => {
		const image = { width: 2, height: 1, data: new Float32Array([0.5, 0.5, 0.5, 1, 0, 0, 0, 0]) };
		expect([...coverageMask(image)]).toEqual([1, 0]);
		const d = displayImage(image);
		expect(d[0]).toBeCloseTo(srgbEncode(0.46), 6);
		expect(d[3]).toBe(0);
		expect(median([3, 1, 2])).toBe(2);
		expect(median([4, 1, 2, 3])).toBe(2.5);
	});
});
