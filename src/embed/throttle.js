// A throttle for embed.html's camerachange events (issue 17): a drag changes the camera every
// frame, and a parent gets at most one message an interval. No DOM, so it runs under Node in the
// unit tests.

/**
 * `fn` called at most once every `intervalMs`: the first call at once, later ones with the newest
 * arguments when the interval has passed (trailing), so the last change always arrives.
 * `flush()` makes a pending call now (before camerastop, so the stop follows the last change);
 * `cancel()` drops it. `clock` (tests): {now, setTimeout, clearTimeout}.
 */
export function throttle(fn, intervalMs, clock = globalThis) {
	const now = clock.now ?? (() => performance.now());
	let last = Number.NEGATIVE_INFINITY;
	let timer = null;
	let pending = null;
	const fire = () => {
		timer = null;
		last = now();
		const args = pending;
		pending = null;
		fn(...args);
	};
	const call = (...args) => {
		pending = args;
		if (timer !== null) return;
		const wait = last + intervalMs - now();
		if (wait <= 0) fire();
		else timer = clock.setTimeout(fire, wait);
	};
	call.flush = () => {
		if (timer === null) return;
		clock.clearTimeout(timer);
		fire();
	};
	call.cancel = () => {
		clock.clearTimeout(timer);
		timer = null;
		pending = null;
	};
	return call;
}
