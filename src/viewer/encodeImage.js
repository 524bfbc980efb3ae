// The encodings of Viewer.screenshot (issue 17, "Screenshot parity": the options of a canvas's
// toBlob, as model-viewer's toBlob has them): PNG, JPEG or WebP from the canvas, and 16-bit PNG
// from the display pass drawn into a float target (src/viewer/displayPixels.js), since a canvas
// holds 8 bits a channel. No WebGL here: the checks and the byte work run under Node in the tests.

/** The mime types a screenshot can be. */
export const SCREENSHOT_TYPES = Object.freeze(["image/png", "image/jpeg", "image/webp"]);

/**
 * Throws an Error naming the field when the options cannot be honoured: an unknown mimeType, a
 * quality outside 0…1 (toBlob's), a bitDepth other than 8 or 16 (16 with PNG only), or
 * transparent with JPEG (which has no alpha channel).
 */
export function checkScreenshotOptions({ mimeType, quality, bitDepth, transparent }, where = "screenshot") {
	if (!SCREENSHOT_TYPES.includes(mimeType)) {
		throw new Error(
			`${where}: mimeType ${JSON.stringify(mimeType)} is not one of ${SCREENSHOT_TYPES.join(", ")}`,
		);
	}
	if (quality !== undefined && !(typeof quality === "number" && quality >= 0 && quality <= 1)) {
		throw new Error(`${where}: quality ${JSON.stringify(quality)} is not a number from 0 to 1`);
	}
	if (bitDepth !== 8 && bitDepth !== 16) {
		throw new Error(`${where}: bitDepth ${JSON.stringify(bitDepth)} is not 8 or 16`);
	}
	if (bitDepth === 16 && mimeType !== "image/png") {
		throw new Error(`${where}: bitDepth 16 needs mimeType image/png, not ${mimeType}`);
	}
	if (typeof transparent !== "boolean") {
		throw new Error(`${where}: transparent ${JSON.stringify(transparent)} is not true or false`);
	}
	if (transparent && mimeType === "image/jpeg") {
		throw new Error(`${where}: transparent: image/jpeg has no alpha channel; use image/png or image/webp`);
	}
}

/**
 * The bytes of a data: URL of `mimeType` (canvas.toDataURL's). A browser that cannot encode a
 * type returns a PNG instead, silently: that is an Error here, not a mislabelled file.
 */
export function dataUrlBytes(url, mimeType) {
	const comma = url.indexOf(",");
	const type = url.slice(5, url.search(/[;,]/));
	if (!url.startsWith("data:") || comma < 0 || type !== mimeType) {
		throw new Error(`screenshot: this browser cannot encode ${mimeType} (it gave ${type || "no image"})`);
	}
	const binary = atob(url.slice(comma + 1));
	return Uint8Array.from(binary, (c) => c.charCodeAt(0));
}

/**
 * 16-bit RGBA, rows from the top, of the display pass's float pixels (RGBA, rows from the bottom
 * as GL reads them, output colour in 0…1). `premultiplied` (a transparent background: the canvas
 * holds colour × coverage): the colour is divided by the alpha, as PNG stores straight alpha and
 * as the canvas's toDataURL does for 8 bits.
 * @returns {Uint16Array}
 */
export function toRgba16(data, width, height, { premultiplied = false } = {}) {
	const out = new Uint16Array(width * height * 4);
	const quantise = (v) => Math.round(Math.min(1, Math.max(0, v)) * 65535);
	const row = width * 4;
	for (let y = 0; y < height; y++) {
		const from = (height - 1 - y) * row;
		for (let x = 0; x < row; x += 4) {
			const alpha = Math.min(1, Math.max(0, data[from + x + 3]));
			const scale = premultiplied ? (alpha > 0 ? 1 / alpha : 0) : 1;
			for (let c = 0; c < 3; c++) out[y * row + x + c] = quantise(data[from + x + c] * scale);
			out[y * row + x + 3] = quantise(alpha);
		}
	}
	return out;
}

/** A 16-bit RGBA PNG of `rgba16` (toRgba16's); fast-png is fetched only when one is asked for. */
export async function encodePng16(width, height, rgba16) {
	const { encode } = await import("fast-png");
	return encode({ width, height, data: rgba16, depth: 16, channels: 4 });
}
