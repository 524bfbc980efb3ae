import { describe, expect, it } from "vitest";
import {
	orbitLimits,
	parseAngle,
	parseDelay,
	parseInteractionPrompt,
	parseLength,
	parseOrbitLimit,
	parseRotationRate,
} from "../../src/element/cameraAttributes.js";

// The camera attributes' parsing (issue 16; src/element/cameraAttributes.js): model-viewer's
// forms, "auto" as null (from the box), and every bad value refused naming its attribute.

describe("the camera attributes", () => {
	it("reads angles and distances in their units", () => {
		expect(parseAngle("90deg", "a")).toBeCloseTo(Math.PI / 2, 15);
		expect(parseAngle("-0.5rad", "a")).toBe(-0.5);
		expect(parseAngle(".5rad", "a")).toBe(0.5);
		expect(parseLength("0.4m", "a")).toBe(0.4);
		expect(parseLength("40cm", "a")).toBeCloseTo(0.4, 15);
		expect(parseLength("400mm", "a")).toBeCloseTo(0.4, 15);
	});

	it("reads min- and max-camera-orbit as the viewer's limits, auto as null", () => {
		expect(parseOrbitLimit("auto 20deg 10cm", "min-camera-orbit")).toEqual({
			theta: null,
			phi: (20 * Math.PI) / 180,
			radius: 0.1,
		});
		expect(parseOrbitLimit(null, "x")).toEqual({ theta: null, phi: null, radius: null });
		expect(orbitLimits("-90deg auto 0.2m", "90deg 80deg auto")).toEqual({
			minAzimuthAngle: -Math.PI / 2,
			maxAzimuthAngle: Math.PI / 2,
			minPolarAngle: null,
			maxPolarAngle: (80 * Math.PI) / 180,
			minDistance: 0.2,
			maxDistance: null,
		});
	});

	it("reads the auto-rotation's rate and delay, model-viewer's defaults when absent", () => {
		expect(parseRotationRate(null)).toBe(5.625);
		expect(parseRotationRate("30deg")).toBeCloseTo(30, 12);
		expect(parseRotationRate("-100%")).toBe(-5.625);
		expect(parseRotationRate(`${Math.PI}rad`)).toBeCloseTo(180, 12);
		expect(parseDelay(null)).toBe(3000);
		expect(parseDelay("0")).toBe(0);
		expect(parseDelay(" 1500 ")).toBe(1500);
		expect(parseInteractionPrompt(null)).toBe("auto");
		expect(parseInteractionPrompt("none")).toBe("none");
	});

	it.each([
		[
			() => parseOrbitLimit("10deg 20deg", "min-camera-orbit"),
			'min-camera-orbit: "10deg 20deg" is not three values',
		],
		[() => parseOrbitLimit("10 20deg 1m", "max-camera-orbit"), 'max-camera-orbit: "10" is not an angle'],
		[() => parseOrbitLimit("auto auto 50%", "max-camera-orbit"), 'max-camera-orbit: "50%" is not a distance'],
		[() => parseOrbitLimit("auto auto -1m", "min-camera-orbit"), 'min-camera-orbit: "-1m" is not a distance'],
		[() => parseRotationRate("fast"), 'rotation-per-second: "fast" is not an angle'],
		[() => parseRotationRate("30"), 'rotation-per-second: "30" is not an angle'],
		[() => parseDelay("soon"), 'auto-rotate-delay: "soon" is not a number of milliseconds'],
		[() => parseDelay("-1"), 'auto-rotate-delay: "-1" is not a number'],
		[() => parseDelay(""), 'auto-rotate-delay: "" is not a number'],
		[() => parseInteractionPrompt("when-focused"), 'interaction-prompt: "when-focused" is not auto or none'],
	])("refuses a bad value, naming the attribute (%#)", (parse, message) => {
		expect(parse).toThrow(message);
	});
});
