import { describe, expect, it } from "vitest";
import { TAP_MAX_MOVE_PX, TAP_MAX_MS, watchTaps } from "../../src/element/watchTaps.js";

// watchTaps (issue 16's select event): a click or tap is one pointer down and up within
// TAP_MAX_MS, never farther than TAP_MAX_MOVE_PX from where it went down; a drag, a long press, a
// second pointer (a pinch), another mouse button or a cancelled pointer are not taps. The events
// are real Events with the PointerEvent fields watchTaps reads (Node has no PointerEvent).

/** An EventTarget standing for the canvas, its box at (10, 20). */
function canvas() {
	const target = new EventTarget();
	target.getBoundingClientRect = () => ({ left: 10, top: 20, width: 200, height: 100 });
	return target;
}

function pointer(type, { id = 1, x = 0, y = 0, t = 0, primary = true, button = 0 } = {}) {
	const event = new Event(type);
	Object.assign(event, { pointerId: id, clientX: x, clientY: y, isPrimary: primary, button });
	Object.defineProperty(event, "timeStamp", { value: t });
	return event;
}

/** The taps of a sequence of [type, fields] pointer events. */
function taps(sequence) {
	const target = canvas();
	const seen = [];
	const stop = watchTaps(target, (x, y) => seen.push([x, y]));
	for (const [type, fields] of sequence) target.dispatchEvent(pointer(type, fields));
	stop();
	return seen;
}

describe("watchTaps", () => {
	it("reports a click where the pointer went up, in the element's CSS pixels", () => {
		expect(
			taps([
				["pointerdown", { x: 50, y: 60, t: 0 }],
				["pointermove", { x: 52, y: 61, t: 50 }],
				["pointerup", { x: 53, y: 62, t: 120 }],
			]),
		).toEqual([[43, 42]]);
	});

	it("takes no drag, even one that comes back, and no long press", () => {
		const far = 50 + TAP_MAX_MOVE_PX + 1;
		expect(
			taps([
				["pointerdown", { x: 50, y: 60, t: 0 }],
				["pointermove", { x: far, y: 60, t: 40 }],
				["pointerup", { x: 50, y: 60, t: 80 }],
			]),
		).toEqual([]);
		expect(
			taps([
				["pointerdown", { x: 50, y: 60, t: 0 }],
				["pointerup", { x: 50, y: 60, t: TAP_MAX_MS }],
			]),
		).toEqual([]);
	});

	it("takes no pinch, no other button, no cancelled pointer; the next tap counts again", () => {
		expect(
			taps([
				["pointerdown", { id: 1, x: 50, y: 60, t: 0 }],
				["pointerdown", { id: 2, x: 90, y: 60, t: 10, primary: false }],
				["pointerup", { id: 2, x: 90, y: 60, t: 60 }],
				["pointerup", { id: 1, x: 50, y: 60, t: 70 }],
				["pointerdown", { x: 50, y: 60, t: 100, button: 2 }],
				["pointerup", { x: 50, y: 60, t: 150, button: 2 }],
				["pointerdown", { x: 50, y: 60, t: 200 }],
				["pointercancel", { x: 50, y: 60, t: 210 }],
				["pointerup", { x: 50, y: 60, t: 220 }],
				["pointerdown", { x: 30, y: 40, t: 300 }],
				["pointerup", { x: 30, y: 40, t: 350 }],
			]),
		).toEqual([[20, 20]]);
	});

	it("stops when told", () => {
		const target = canvas();
		const seen = [];
		watchTaps(target, (x, y) => seen.push([x, y]))();
		target.dispatchEvent(pointer("pointerdown", { x: 50, y: 60 }));
		target.dispatchEvent(pointer("pointerup", { x: 50, y: 60, t: 10 }));
		expect(seen).toEqual([]);
	});
});
