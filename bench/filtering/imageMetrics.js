// Image metrics of the filtering benchmark (issue 13), pure functions over float RGBA images
// ({width, height, data: Float32Array}, linear radiance as Viewer.readMean returns it). Images
// are compared as a viewer shows them: three's NeutralToneMapping then the sRGB transfer
// function, in float (peak 1), over the pixels the model covers.

/** three's NeutralToneMapping (Khronos PBR Neutral), exposure 1: the viewer's tone mapping. */
export function neutralToneMap(r, g, b) {
	const start = 0.8 - 0.04;
	const desaturation = 0.15;
	const x = Math.min(r, g, b);
	const offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
	let c = [r - offset, g - offset, b - offset];
	const peak = Math.max(...c);
	if (peak < start) return c;
	const d = 1 - start;
	const newPeak = 1 - (d * d) / (peak + d - start);
	c = c.map((v) => (v * newPeak) / peak);
	const k = 1 - 1 / (desaturation * (peak - newPeak) + 1);
	return c.map((v) => v * (1 - k) + newPeak * k);
}

/** The sRGB transfer function (three's LinearTosRGB), clamped to [0, 1]. */
export function srgbEncode(v) {
	const c = Math.min(1, Math.max(0, v));
	return c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055;
}

/** Float RGB display values (tone mapped, sRGB encoded) of a linear RGBA image, 3 a pixel. */
export function displayImage({ width, height, data }) {
	const out = new Float32Array(width * height * 3);
	for (let i = 0; i < width * height; i++) {
		const [r, g, b] = neutralToneMap(data[4 * i], data[4 * i + 1], data[4 * i + 2]);
		out[3 * i] = srgbEncode(r);
		out[3 * i + 1] = srgbEncode(g);
		out[3 * i + 2] = srgbEncode(b);
	}
	return out;
}

/**
 * PSNR in dB (peak 1) of display image `a` against `b` over the pixels where `mask` is set
 * (all when absent); Infinity when they are equal there.
 */
export function psnr(a, b, mask) {
	let sum = 0;
	let n = 0;
	for (let i = 0; i < a.length / 3; i++) {
		if (mask && !mask[i]) continue;
		for (let c = 0; c < 3; c++) sum += (a[3 * i + c] - b[3 * i + c]) ** 2;
		n += 3;
	}
	if (n === 0) throw new Error("psnr: the mask selects no pixel");
	return sum === 0 ? Number.POSITIVE_INFINITY : 10 * Math.log10(n / sum);
}

/**
 * Flicker of a sequence of display images: the mean absolute difference between consecutive
 * frames, over the masked pixels and the three channels (issue 13: under a slow orbit).
 */
export function flicker(frames, mask) {
	if (frames.length < 2) throw new Error("flicker: needs at least two frames");
	let sum = 0;
	let n = 0;
	for (let f = 1; f < frames.length; f++) {
		const a = frames[f - 1];
		const b = frames[f];
		for (let i = 0; i < a.length / 3; i++) {
			if (mask && !mask[i]) continue;
			for (let c = 0; c < 3; c++) sum += Math.abs(b[3 * i + c] - a[3 * i + c]);
			n += 3;
		}
	}
	return sum / n;
}

/** The pixels a linear RGBA image covers: alpha above half (the background is cleared to 0). */
export function coverageMask({ width, height, data }) {
	const mask = new Uint8Array(width * height);
	for (let i = 0; i < width * height; i++) mask[i] = data[4 * i + 3] > 0.5 ? 1 : 0;
	return mask;
}

/** The median of a list of numbers. */
export function median(values) {
	const s = [...values].sort((x, y) => x - y);
	const m = s.length >> 1;
	return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}
