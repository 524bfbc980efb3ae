import { extname } from "node:path";

// The output formats of npm run render (issue 17): the name on the command line or in a jobs file,
// what Viewer.screenshot is asked for (src/viewer/encodeImage.js), and the file extensions that
// go with it. An output's extension picks the format when none is given; a known extension that
// contradicts the format given is refused.

export const FORMATS = Object.freeze({
	png: { mimeType: "image/png", bitDepth: 8, extensions: [".png"] },
	png16: { mimeType: "image/png", bitDepth: 16, extensions: [".png"] },
	jpeg: { mimeType: "image/jpeg", bitDepth: 8, extensions: [".jpg", ".jpeg"] },
	webp: { mimeType: "image/webp", bitDepth: 8, extensions: [".webp"] },
});

export const FORMAT_NAMES = Object.freeze(Object.keys(FORMATS));

/** The formats whose encoder takes a quality (canvas.toDataURL's 0…1). */
export const LOSSY = Object.freeze(["jpeg", "webp"]);

const BY_EXTENSION = { ".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".webp": "webp" };

/**
 * The format of output `out`: `format` when given, else the one its extension names, else png.
 * @returns {{format: string} | {error: string}} error: why they disagree, worded after the value
 */
export function outputFormat(out, format) {
	const implied = BY_EXTENSION[extname(out).toLowerCase()];
	if (format === undefined) return { format: implied ?? "png" };
	if (!FORMATS[format]) return { error: `${format} is not one of ${FORMAT_NAMES.join(", ")}` };
	if (implied && !FORMATS[format].extensions.includes(extname(out).toLowerCase())) {
		return {
			error: `${format} does not fit the output ${out} (${FORMATS[format].extensions.join(" or ")} is needed)`,
		};
	}
	return { format };
}

/** The options of Viewer.screenshot for a format and an optional quality. */
export function screenshotOptions(format, quality) {
	const { mimeType, bitDepth } = FORMATS[format];
	return { mimeType, bitDepth, ...(quality !== undefined && LOSSY.includes(format) ? { quality } : {}) };
}

/**
 * Whether a prepared job's scene has a transparent background: the screenshot is then asked for
 * transparency too (Viewer.screenshot's own option, which sets the background back after).
 */
export const transparent = (prepared) => prepared.document.background === "transparent";
