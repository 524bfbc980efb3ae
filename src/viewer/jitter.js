// The sub-pixel offsets of an accumulation's samples (issue 13, "Antialiasing and progressive
// refinement"): a low-discrepancy sequence, so that any prefix of the samples covers the pixel
// evenly and the running mean converges faster than with random offsets. Pure: no WebGL.

/** The radical inverse of `index` in `base` (the Halton sequence's `index`-th value), in [0, 1). */
export function halton(index, base) {
	let fraction = 1;
	let value = 0;
	for (let i = index; i > 0; i = Math.floor(i / base)) {
		fraction /= base;
		value += fraction * (i % base);
	}
	return value;
}

/**
 * The offset of sample `i` from the pixel centre, in pixels, as [x, y]: sample 0 at the centre
 * (so a one-sample frame is today's frame), sample i ≥ 1 at Halton(2, 3) of index i minus 0.5,
 * in [−0.5, 0.5)².
 */
export function jitter(i) {
	if (!Number.isSafeInteger(i) || i < 0) throw new Error(`jitter: sample ${i} is not a whole number ≥ 0`);
	if (i === 0) return [0, 0];
	return [halton(i, 2) - 0.5, halton(i, 3) - 0.5];
}
