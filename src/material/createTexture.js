import {
	DataArrayTexture,
	DataTexture,
	HalfFloatType,
	NearestFilter,
	RedFormat,
	RGBAFormat,
	RGBAIntegerFormat,
	RGBFormat,
	RGIntegerFormat,
	UnsignedByteType,
	UnsignedShortType,
} from "three";

// three.js format, type and the sized internal format for each packed texture format. RGB16F
// has no default mapping in three r187, so the internal format is always given explicitly.
const GL_FORMATS = {
	rg8ui: [RGIntegerFormat, UnsignedByteType, "RG8UI"],
	rgba16ui: [RGBAIntegerFormat, UnsignedShortType, "RGBA16UI"],
	rgba16f: [RGBAFormat, HalfFloatType, "RGBA16F"],
	rgb16f: [RGBFormat, HalfFloatType, "RGB16F"],
	r16f: [RedFormat, HalfFloatType, "R16F"],
};

/**
 * A three.js data texture for decoded texels (src/material/decodeTexture.js): a DataArrayTexture when
 * the file has layers, else a DataTexture; nearest filtering, no mipmaps, rows as stored (no
 * flip), tightly packed rows (RGB16F rows need not be 4-byte aligned).
 */
export function createTexture(decoded) {
	const [format, type, internalFormat] = GL_FORMATS[decoded.format];
	const texture = decoded.layers
		? new DataArrayTexture(decoded.data, decoded.width, decoded.height, decoded.layers)
		: new DataTexture(decoded.data, decoded.width, decoded.height);
	texture.format = format;
	texture.type = type;
	texture.internalFormat = internalFormat;
	texture.minFilter = texture.magFilter = NearestFilter;
	texture.generateMipmaps = false;
	texture.flipY = false;
	texture.unpackAlignment = 1;
	texture.needsUpdate = true;
	return texture;
}
