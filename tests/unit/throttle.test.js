import { describe, expect, it } from "vitest";
import { throttle } from "../../src/embed/throttle.js";

// throttle (issue 17's camerachange): the first call at once, then at most one an interval with
// the newest arguments; flush sends the pending one at once. A fake clock.
function fakeClock() {
	let time = 0;
	let timers = [];
	return {
		now: () => time,
		setTimeout: (fn, ms) => {
			const timer = { fn, at: time + ms };
			timers.push(timer);
			return timer;
		},
		clearTimeout: (timer) => {
			timers = timers.filter((t) => t !== timer);
		},
		advance(ms) {
			time += ms;
			for (const t of timers.filter((t) => t.at <= time)) {
				timers = timers.filter((x) => x !== t);
				t.fn();
			}
		},
	};
}

describe("throttle", () => {
	it("passes the first call, then the newest of each interval", () => {
		const clock = fakeClock();
		const got = [];
		const change = throttle((v) => got.push(v), 100, clock);
		change(1);
		for (let v = 2; v <= 10; v++) {
			clock.advance(16);
			change(v);
		}
		// 0 ms: 1; at 100 ms the newest (7, called at 96 ms); 144 ms: 10 is pending.
		expect(got).toEqual([1, 7]);
		clock.advance(100);
		expect(got).toEqual([1, 7, 10]);
	});

	it("flushes a pending call at once, and cancel drops it", () => {
		const clock = fakeClock();
		const got = [];
		const change = throttle((v) => got.push(v), 100, clock);
		change("a");
		change("b");
		change.flush();
		expect(got).toEqual(["a", "b"]);
		change.flush(); // nothing pending
		clock.advance(10);
		change("c");
		change.cancel();
		clock.advance(500);
		expect(got).toEqual(["a", "b"]);
	});
});
