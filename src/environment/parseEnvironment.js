import { FloatType } from "three";
import { HDRLoader } from "three/examples/jsm/loaders/HDRLoader.js";

// Equirectangular HDR environments (issue 15): Radiance RGBE `.hdr` and OpenEXR `.exr`, decoded
// by three r187's own loaders, checked once here with one clear error each (docs/environment.md).
//
// Row order, as read in three r187:
// - HDRLoader returns the rows in file order, which for the only orientation it reads
//   ("-Y H +X W") is from the top, and sets flipY: true so that the top lands at v = 1.
// - EXRLoader writes each scanline y (counted down from the data window's top) to output row
//   H − 1 − y, so its rows are bottom-up, and sets flipY: false.
// Both end with the zenith at v = 1 of the texture, where three's equirectUv puts +y. Here both
// are returned rows from the top; environmentTexture.js uploads them with flipY: true.
//
// How they fail, as read in three r187: both throw Errors from parse() for bad headers; HDRLoader
// returns short data for a truncated flat (uncompressed) file and zeros for the missing part of a
// truncated run-length file, without a word; EXRLoader throws RangeErrors past the end of a
// truncated file, and writes console.error or console.warn for an unsupported type or a header
// attribute it skips. So the Radiance header and scanlines are walked here before decoding, every
// decoded length is checked against width × height, and the loaders' console output is caught
// (the e2e tests fail on any console error) and turned into this module's errors.

/** The smallest map accepted, in texels (a coarser one is not an environment worth lighting by). */
export const MIN_ENVIRONMENT_WIDTH = 16;
export const MIN_ENVIRONMENT_HEIGHT = 8;
/** The largest map accepted: 8192 is WebGL2's common MAX_TEXTURE_SIZE (512 MiB as RGBA float32). */
export const MAX_ENVIRONMENT_WIDTH = 8192;
export const MAX_ENVIRONMENT_HEIGHT = 4096;

/** Bytes of a Radiance header searched for its resolution line (real headers are under 1 kB). */
const MAX_RADIANCE_HEADER = 64 * 1024;
const RADIANCE_MAGIC = ["#?RADIANCE", "#?RGBE"];
const EXR_MAGIC = [0x76, 0x2f, 0x31, 0x01];

/** three's EXRLoader, once loadExrDecoder has fetched it. */
let EXRLoader = null;

/**
 * Fetches three's EXR decoder (EXRLoader and its inflate; about 12 kB of gzipped JavaScript),
 * which the viewer's bundle leaves out: a page pays for it only when it shows an .exr (issue 16).
 */
export async function loadExrDecoder() {
	EXRLoader ??= (await import("three/examples/jsm/loaders/EXRLoader.js")).EXRLoader;
}

/**
 * Makes parseEnvironment ready for `bytes`: loads the EXR decoder when they are an EXR file
 * (nothing to do for a Radiance file).
 * @param {ArrayBuffer | Uint8Array} bytes
 */
export async function prepareEnvironment(bytes) {
	const view = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
	if (EXR_MAGIC.every((b, i) => view[i] === b)) await loadExrDecoder();
}

/**
 * Parse an equirectangular environment file (an EXR only after prepareEnvironment or
 * loadExrDecoder).
 *
 * @param {ArrayBuffer | Uint8Array} bytes the whole file
 * @param {string} where the file's name or URL, for messages
 * @returns {{width: number, height: number, data: Float32Array, format: "hdr" | "exr"}} linear RGBA
 *   (alpha 1), width × height × 4 floats, rows from the top (row 0 touches the zenith)
 */
export function parseEnvironment(bytes, where) {
	const view = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
	// The loaders take an ArrayBuffer of exactly the file (EXRLoader reads it from byte 0).
	const buffer =
		view.byteOffset === 0 && view.byteLength === view.buffer.byteLength ? view.buffer : view.slice().buffer;
	const format = detectFormat(view, where);
	const map = format === "hdr" ? parseRadiance(view, buffer, where) : parseExr(view, buffer, where);
	checkTexels(map, where);
	return { ...map, format };
}

function detectFormat(view, where) {
	if (EXR_MAGIC.every((b, i) => view[i] === b)) return "exr";
	const start = String.fromCharCode(...view.subarray(0, 16));
	if (RADIANCE_MAGIC.some((m) => start.startsWith(m))) return "hdr";
	throw new Error(`${where}: not an HDR (Radiance) or EXR file: it ${describeStart(view)}`);
}

/** "is empty", `starts with "text"` or "starts with bytes 89 50 4e 47 …". */
function describeStart(view) {
	if (view.length === 0) return "is empty";
	const head = view.subarray(0, 16);
	const more = view.length > head.length ? "…" : "";
	if (head.every((b) => (b >= 0x20 && b < 0x7f) || b === 0x09 || b === 0x0a || b === 0x0d)) {
		return `starts with ${JSON.stringify(String.fromCharCode(...head))}${more}`;
	}
	const hex = [...head.subarray(0, 8)].map((b) => b.toString(16).padStart(2, "0")).join(" ");
	return `starts with bytes ${hex}${view.length > 8 ? " …" : ""}`;
}

function checkSize(width, height, where) {
	const size = `${width} × ${height} texels`;
	if (width < MIN_ENVIRONMENT_WIDTH || height < MIN_ENVIRONMENT_HEIGHT) {
		throw new Error(
			`${where}: ${size}; an environment needs at least ${MIN_ENVIRONMENT_WIDTH} × ${MIN_ENVIRONMENT_HEIGHT} texels`,
		);
	}
	if (width !== 2 * height) {
		throw new Error(`${where}: ${size}; an equirectangular environment is twice as wide as high (2:1)`);
	}
	if (width > MAX_ENVIRONMENT_WIDTH || height > MAX_ENVIRONMENT_HEIGHT) {
		throw new Error(
			`${where}: ${size}; the largest environment read is ${MAX_ENVIRONMENT_WIDTH} × ${MAX_ENVIRONMENT_HEIGHT}`,
		);
	}
}

// --- Radiance RGBE ---------------------------------------------------------------------------

function parseRadiance(view, buffer, where) {
	const { width, height, dataStart } = radianceHeader(view, where);
	checkSize(width, height, where);
	checkRadiancePixels(view, dataStart, width, height, where);
	const texData = quietly(() => new HDRLoader().setDataType(FloatType).parse(buffer), "HDR", where);
	return decoded(texData, width, height, "HDR", where);
}

/** Width, height and where the pixels start, from the header lines (as HDRLoader reads them). */
function radianceHeader(view, where) {
	const end = Math.min(view.length, MAX_RADIANCE_HEADER);
	let pos = 0;
	let format = null;
	while (pos < end) {
		let eol = pos;
		while (eol < end && view[eol] !== 0x0a) eol++;
		if (eol === end) break;
		// A line this long is a comment or binary, not a FORMAT or resolution line.
		const line = eol - pos > 1024 ? "" : String.fromCharCode(...view.subarray(pos, eol));
		pos = eol + 1;
		const fmt = /^\s*FORMAT=(\S+)\s*$/.exec(line);
		if (fmt) format = fmt[1];
		const size = /^\s*-Y\s+(\d+)\s+\+X\s+(\d+)\s*$/.exec(line);
		if (size) {
			if (format !== "32-bit_rle_rgbe") {
				const got = format === null ? "no FORMAT line" : `FORMAT=${format}`;
				throw new Error(`${where}: Radiance header has ${got}; only 32-bit_rle_rgbe (RGB) is read`);
			}
			return { width: Number(size[2]), height: Number(size[1]), dataStart: pos };
		}
		if (/^\s*[-+][XY]\s+\d+\s+[-+][XY]\s+\d+\s*$/.test(line)) {
			throw new Error(
				`${where}: Radiance resolution "${line.trim()}" is not supported; only "-Y H +X W" (rows from the top) is read`,
			);
		}
	}
	const why = end < view.length ? `in its first ${end} bytes` : "(truncated header)";
	throw new Error(`${where}: Radiance header has no resolution line "-Y H +X W" ${why}`);
}

/**
 * Walk the pixel data as HDRLoader decodes it, so that a truncated or corrupt file is refused
 * by name instead of decoding to zeros: flat data (widths under 8, or no run-length marker)
 * must be exactly width × height × 4 bytes; run-length data must hold `height` whole scanlines.
 */
function checkRadiancePixels(view, start, width, height, where) {
	const b = view.subarray(start);
	const expected = width * height * 4;
	const rle = width >= 8 && width <= 0x7fff && b[0] === 2 && b[1] === 2 && !(b[2] & 0x80);
	if (!rle) {
		if (b.length !== expected) {
			const what = b.length < expected ? "truncated" : "bytes after the texels";
			throw new Error(
				`${where}: Radiance pixel data is ${b.length} bytes, not run-length encoded, and ${width} × ${height} uncompressed texels need ${expected} (${what})`,
			);
		}
		return;
	}
	const scanline = 4 * width;
	let pos = 0;
	for (let row = 0; row < height; row++) {
		const truncated = () =>
			new Error(
				`${where}: Radiance data truncated in scanline ${row} of ${height} (file ends at byte ${view.length})`,
			);
		if (pos + 4 > b.length) throw truncated();
		if (b[pos] !== 2 || b[pos + 1] !== 2 || ((b[pos + 2] << 8) | b[pos + 3]) !== width) {
			throw new Error(
				`${where}: Radiance scanline ${row} does not start with a run-length marker for width ${width} (corrupt)`,
			);
		}
		pos += 4;
		let filled = 0;
		while (filled < scanline) {
			if (pos >= b.length) throw truncated();
			let count = b[pos++];
			const run = count > 128;
			if (run) count -= 128;
			if (count === 0 || filled + count > scanline) {
				throw new Error(
					`${where}: Radiance scanline ${row} has a bad run (length ${count} at byte ${start + pos - 1}; corrupt)`,
				);
			}
			pos += run ? 1 : count;
			if (pos > b.length) throw truncated();
			filled += count;
		}
	}
}

// --- OpenEXR ---------------------------------------------------------------------------------

function parseExr(view, buffer, where) {
	const { width, height } = exrDataWindow(view, where);
	checkSize(width, height, where);
	if (!EXRLoader) throw new Error(`${where}: the EXR decoder is not loaded (await prepareEnvironment first)`);
	const texData = quietly(() => new EXRLoader().setDataType(FloatType).parse(buffer), "EXR", where);
	const map = decoded(texData, width, height, "EXR", where);
	flipRows(map.data, width, height); // EXRLoader's rows are bottom-up (see the top of this file)
	return map;
}

/**
 * The first part's data window size, from the header's attributes (name, type, size, value).
 * Every header is walked to its end (all parts of a multi-part file), because EXRLoader reads
 * header strings past the end of a truncated file without stopping.
 */
function exrDataWindow(view, where) {
	const dv = new DataView(view.buffer, view.byteOffset, view.byteLength);
	const truncated = () => new Error(`${where}: EXR header truncated at byte ${view.length}`);
	if (view.length < 8) throw truncated();
	const multiPart = (dv.getUint32(4, true) & 0x1000) !== 0; // version field, bit 12
	const cString = (at) => {
		let end = at;
		while (end < view.length && view[end] !== 0) end++;
		if (end >= view.length) throw truncated();
		return [String.fromCharCode(...view.subarray(at, Math.min(end, at + 256))), end + 1];
	};
	let size = null;
	let pos = 8; // magic number and version field
	for (let part = 0; ; part++) {
		if (part > 0 && (!multiPart || cString(pos)[0] === "")) break; // multi-part: an empty header ends
		for (;;) {
			const [name, afterName] = cString(pos);
			pos = afterName;
			if (name === "") break;
			const [, afterType] = cString(afterName);
			if (afterType + 4 > view.length) throw truncated();
			const bytes = dv.getInt32(afterType, true);
			const value = afterType + 4;
			if (bytes < 0 || value + bytes > view.length) throw truncated();
			if (name === "dataWindow" && part === 0) {
				if (bytes !== 16) throw new Error(`${where}: EXR dataWindow is ${bytes} bytes, not a box2i (16)`);
				const [xMin, yMin, xMax, yMax] = [0, 4, 8, 12].map((o) => dv.getInt32(value + o, true));
				size = { width: xMax - xMin + 1, height: yMax - yMin + 1 };
			}
			pos = value + bytes;
		}
	}
	if (size === null) throw new Error(`${where}: EXR header has no dataWindow`);
	return size;
}

function flipRows(data, width, height) {
	const stride = width * 4;
	const row = new Float32Array(stride);
	for (let top = 0, bottom = height - 1; top < bottom; top++, bottom--) {
		row.set(data.subarray(top * stride, (top + 1) * stride));
		data.copyWithin(top * stride, bottom * stride, (bottom + 1) * stride);
		data.set(row, bottom * stride);
	}
}

// --- both --------------------------------------------------------------------------------------

/**
 * Run a loader's parse() with console.error and console.warn caught: an error message fails the
 * file, a warning (a header attribute skipped) is dropped. Any exception becomes this module's.
 */
function quietly(parse, kind, where) {
	const { error, warn } = console;
	const errors = [];
	console.error = (...args) => errors.push(args.map(String).join(" "));
	console.warn = () => {};
	let result;
	try {
		result = parse();
	} catch (e) {
		throw new Error(`${where}: malformed or truncated ${kind} file (${e?.message ?? e})`);
	} finally {
		console.error = error;
		console.warn = warn;
	}
	if (errors.length) throw new Error(`${where}: malformed ${kind} file (${errors[0]})`);
	return result;
}

/** The loader's result checked against the header's size; alpha set to 1. */
function decoded(texData, width, height, kind, where) {
	const { data } = texData ?? {};
	if (texData?.width !== width || texData?.height !== height) {
		throw new Error(
			`${where}: ${kind} decoded to ${texData?.width} × ${texData?.height} texels, the header says ${width} × ${height}`,
		);
	}
	if (!(data instanceof Float32Array) || data.length !== width * height * 4) {
		throw new Error(
			`${where}: ${kind} decoded to ${data?.length ?? 0} floats, ${width} × ${height} RGBA texels need ${width * height * 4} (malformed or truncated)`,
		);
	}
	for (let i = 3; i < data.length; i += 4) data[i] = 1; // an EXR's own alpha is not opacity here
	return { width, height, data };
}

/** Refuse the first NaN, infinite or negative value (rows from the top). */
function checkTexels({ width, data }, where) {
	for (let i = 0; i < data.length; i++) {
		const v = data[i];
		if (v >= 0 && v < Number.POSITIVE_INFINITY) continue; // alpha is 1 by now
		const texel = i >> 2;
		const [column, row] = [texel % width, Math.floor(texel / width)];
		throw new Error(
			`${where}: texel (column ${column}, row ${row} from the top) channel ${"RGB"[i & 3]} is ${v}; an environment's radiance is finite and ≥ 0`,
		);
	}
}
