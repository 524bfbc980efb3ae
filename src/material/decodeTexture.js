import { read as readKTX2 } from "three/examples/jsm/libs/ktx-parse.module.js";
import { MAX_TEXTURE_BYTES, MAX_ZSTD_RATIO, ZSTD_RATIO_FLOOR } from "./limits.js";
import { TEXTURE_FORMATS } from "./textureFormats.js";

const KTX2_ZSTD = 2; // KTX2 supercompression scheme
let zstd = null;

/**
 * Decodes one texture file of a packed material into its texels, without WebGL: a KTX2 file
 * (raw or zstd-supercompressed, read with three's ktx-parse) or a 16-bit PNG (fast-png; the
 * words are bit-cast halfs or integers, layers stacked vertically). Checks it against the
 * manifest's entry and throws an Error naming the file and what differs. Every size the file
 * declares (a KTX2 header and level index, a PNG header) is checked against the entry before
 * anything of that size is decoded or allocated, and the entry's own size against
 * MAX_TEXTURE_BYTES (src/material/limits.js).
 *
 * @param {{file: string, container: string, format: string, width: number, height: number,
 *   layers: number, supercompression: string}} spec - the manifest's texture entry
 * @param {ArrayBuffer} buffer
 * @returns {Promise<{width: number, height: number, layers: number, format: string,
 *   data: Uint8Array|Uint16Array}>}
 */
export async function decodeTexture(spec, buffer, where = spec.file) {
	const format = TEXTURE_FORMATS[spec.format];
	if (!format) throw new Error(`${where}: unknown texture format ${spec.format}`);
	const needed = textureBytes(spec);
	if (needed > MAX_TEXTURE_BYTES) {
		throw new Error(
			`${where}: a ${spec.width}×${spec.height} ${spec.format} texture with ${spec.layers} layers takes ` +
				`${needed} bytes, more than the ${MAX_TEXTURE_BYTES} the viewer decodes`,
		);
	}
	const decoded =
		spec.container === "ktx2"
			? await decodeKTX2(spec, buffer, where)
			: await decodePNG16(spec, buffer, where);
	const expected = spec.width * spec.height * Math.max(spec.layers, 1) * format.channels;
	if (decoded.width !== spec.width || decoded.height !== spec.height || decoded.layers !== spec.layers) {
		throw new Error(
			`${where}: a ${decoded.width}×${decoded.height} texture with ${decoded.layers} layers, ` +
				`the manifest says ${spec.width}×${spec.height} with ${spec.layers}`,
		);
	}
	if (decoded.data.length !== expected) {
		throw new Error(`${where}: ${decoded.data.length} values, expected ${expected} for its size and format`);
	}
	return { ...decoded, format: spec.format };
}

/** Bytes of the texels that a manifest's texture entry describes. */
export function textureBytes(spec) {
	const format = TEXTURE_FORMATS[spec.format];
	return spec.width * spec.height * Math.max(spec.layers, 1) * format.channels * format.bytes;
}

async function decodeKTX2(spec, buffer, where) {
	let container;
	try {
		container = readKTX2(new Uint8Array(buffer));
	} catch (error) {
		throw new Error(`${where}: not a readable KTX2 file (${error.message})`);
	}
	const format = TEXTURE_FORMATS[spec.format];
	if (container.vkFormat !== format.vkFormat) {
		throw new Error(
			`${where}: vkFormat ${container.vkFormat}, the manifest says ${spec.format} (${format.vkFormat})`,
		);
	}
	if (container.levels.length !== 1 || container.faceCount !== 1 || container.pixelDepth > 1) {
		throw new Error(`${where}: expected one level of a 2D or 2D-array texture`);
	}
	const scheme = container.supercompressionScheme;
	if (
		(scheme === KTX2_ZSTD) !== (spec.supercompression === "zstd") ||
		(scheme !== 0 && scheme !== KTX2_ZSTD)
	) {
		throw new Error(
			`${where}: supercompression scheme ${scheme}, the manifest says ${spec.supercompression}`,
		);
	}
	if (
		container.pixelWidth !== spec.width ||
		container.pixelHeight !== spec.height ||
		container.layerCount !== spec.layers
	) {
		throw new Error(
			`${where}: a ${container.pixelWidth}×${container.pixelHeight} texture with ${container.layerCount} ` +
				`layers, the manifest says ${spec.width}×${spec.height} with ${spec.layers}`,
		);
	}
	const level = container.levels[0];
	const needed = textureBytes(spec);
	let bytes = level.levelData;
	if (scheme === KTX2_ZSTD) {
		// The level index declares the decoded size; it must be what the manifest's entry implies
		// before the decoder allocates it (zstddec allocates what it is told, else what the zstd
		// frame claims).
		if (level.uncompressedByteLength !== needed) {
			throw new Error(
				`${where}: level 0 declares ${level.uncompressedByteLength} bytes uncompressed, ` +
					`the manifest's ${spec.width}×${spec.height}×${Math.max(spec.layers, 1)} ${spec.format} needs ${needed}`,
			);
		}
		if (needed > ZSTD_RATIO_FLOOR && needed > MAX_ZSTD_RATIO * bytes.byteLength) {
			throw new Error(
				`${where}: ${bytes.byteLength} bytes of zstd data would expand to ${needed}, ` +
					`${Math.round(needed / bytes.byteLength)} times its size; the limit is ${MAX_ZSTD_RATIO}`,
			);
		}
		if (!zstd) {
			// Fetched only when a material is zstd-supercompressed (issue 16: a page pays only for what
			// it uses; the decoder is 17 kB of gzipped JavaScript and WebAssembly).
			const { ZSTDDecoder } = await import("three/examples/jsm/libs/zstddec.module.js");
			const decoder = new ZSTDDecoder();
			await decoder.init();
			zstd ??= decoder;
		}
		let decoded;
		try {
			decoded = zstd.decode(bytes, needed); // at most `needed` bytes: a larger frame fails
		} catch (error) {
			throw new Error(`${where}: corrupt zstd data (${error.message})`);
		}
		// zstddec returns a failed decode's error code as a length (a slice of its heap of any
		// size): only the exact length is a successful decode.
		if (decoded.byteLength !== needed) {
			throw new Error(
				`${where}: corrupt zstd data: ${bytes.byteLength} stored bytes do not decode to the ` +
					`${needed} bytes level 0 declares`,
			);
		}
		bytes = decoded;
	} else if (bytes.byteLength !== needed) {
		throw new Error(`${where}: level 0 holds ${bytes.byteLength} bytes, its size needs ${needed}`);
	}
	// Copy into an aligned buffer of the right type (KTX2 data is little-endian, as is WebGL).
	const copy = new Uint8Array(bytes.byteLength);
	copy.set(bytes);
	return {
		width: container.pixelWidth,
		height: container.pixelHeight,
		layers: container.layerCount,
		data: new format.ArrayType(copy.buffer),
	};
}

/** Width and height from a PNG's IHDR chunk (its first), or null when the bytes are not a PNG. */
function pngSize(buffer) {
	if (buffer.byteLength < 24) return null;
	const view = new DataView(buffer);
	if (view.getUint32(0) !== 0x89504e47 || view.getUint32(12) !== 0x49484452) return null; // "\x89PNG", "IHDR"
	return { width: view.getUint32(16), height: view.getUint32(20) };
}

async function decodePNG16(spec, buffer, where) {
	// fast-png is fetched only for materials packed as PNG (issue 16: a page pays only for what it
	// uses; the demo's are KTX2).
	const { decode: decodePNG } = await import("fast-png");
	// A header claiming more pixels than the entry needs is refused before fast-png allocates
	// them; other differences are named after decoding, as for KTX2.
	const size = pngSize(buffer);
	const rows = spec.height * Math.max(spec.layers, 1);
	if (size && size.width * size.height > spec.width * rows) {
		throw new Error(
			`${where}: its header says ${size.width}×${size.height} pixels, the manifest's ` +
				`${spec.width}×${spec.height} with ${spec.layers} layers needs ${spec.width}×${rows}`,
		);
	}
	let image;
	try {
		image = decodePNG(new Uint8Array(buffer));
	} catch (error) {
		throw new Error(`${where}: not a readable PNG (${error.message})`);
	}
	const format = TEXTURE_FORMATS[spec.format];
	if (image.depth !== 16 || image.channels !== format.channels) {
		throw new Error(
			`${where}: a ${image.depth}-bit PNG with ${image.channels} channels; ${spec.format} needs 16 bits and ${format.channels}`,
		);
	}
	const layers = spec.layers;
	if (layers && image.height % layers !== 0) {
		throw new Error(`${where}: ${image.height} rows do not split into ${layers} layers`);
	}
	let data = image.data;
	if (format.ArrayType === Uint8Array) {
		if (data.some((v) => v > 255)) throw new Error(`${where}: values above 255 in an 8-bit texture`);
		data = Uint8Array.from(data);
	}
	return { width: image.width, height: layers ? image.height / layers : image.height, layers, data };
}
