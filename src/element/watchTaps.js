// A click or tap on the viewer's canvas, told apart from a drag that orbits (issue 16: the select
// event). One pointer goes down and up again within TAP_MAX_MS, never more than TAP_MAX_MOVE_PX
// from where it went down, and no second pointer joins it (a pinch). Mouse: the main button only.

/** Most CSS pixels a pointer may wander between down and up and still tap. */
export const TAP_MAX_MOVE_PX = 5;
/** Longest press that is still a tap, in ms (a longer one is a press-and-hold, or a slow drag). */
export const TAP_MAX_MS = 500;

/**
 * Calls onTap(x, y) (CSS pixels from the element's top-left corner, where the pointer went up) on
 * every tap on `element`; returns a function that stops watching.
 */
export function watchTaps(element, onTap) {
	let down = null; // {id, x, y, time} of the pointer that may tap
	const moved = (event) => Math.hypot(event.clientX - down.x, event.clientY - down.y) > TAP_MAX_MOVE_PX;
	const listeners = {
		pointerdown(event) {
			// A second pointer makes it a pinch or a two-finger pan, never a tap (the same id again:
			// its up went unseen, outside the element).
			const first = down === null || down.id === event.pointerId;
			down =
				first && event.isPrimary && event.button === 0
					? { id: event.pointerId, x: event.clientX, y: event.clientY, time: event.timeStamp }
					: null;
		},
		pointermove(event) {
			if (down?.id === event.pointerId && moved(event)) down = null;
		},
		pointerup(event) {
			if (down?.id !== event.pointerId) return;
			const tap = !moved(event) && event.timeStamp - down.time < TAP_MAX_MS;
			down = null;
			if (!tap) return;
			const box = element.getBoundingClientRect();
			onTap(event.clientX - box.left, event.clientY - box.top);
		},
		pointercancel(event) {
			if (down?.id === event.pointerId) down = null;
		},
	};
	for (const [type, listener] of Object.entries(listeners)) element.addEventListener(type, listener);
	return () => {
		for (const [type, listener] of Object.entries(listeners)) element.removeEventListener(type, listener);
	};
}
