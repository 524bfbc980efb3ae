/**
 * The data-texture formats of a packed material (manifest version 2, docs/format.md): how many
 * channels, the typed array that holds them, and the KTX2 vkFormat that must match. Integer
 * formats are read with texelFetch from usampler2D(Array); half floats from sampler2D(Array).
 * r16f holds one half a texel: the relief's height field (issue 14).
 */
export const TEXTURE_FORMATS = {
	rg8ui: { channels: 2, bytes: 1, ArrayType: Uint8Array, vkFormat: 20 },
	rgba16ui: { channels: 4, bytes: 2, ArrayType: Uint16Array, vkFormat: 95 },
	rgba16f: { channels: 4, bytes: 2, ArrayType: Uint16Array, vkFormat: 97 },
	rgb16f: { channels: 3, bytes: 2, ArrayType: Uint16Array, vkFormat: 90 },
	r16f: { channels: 1, bytes: 2, ArrayType: Uint16Array, vkFormat: 76 },
};

/** The texture roles of a material, and the format each must have. */
export const TEXTURE_ROLES = {
	texels: "rg8ui",
	lobes: "rgba16ui",
	lobeTable: "rgba16f",
	residual: "rgb16f",
	lpca: "rgba16f",
	height: "r16f", // relief (issue 14): heights in level-0 texel widths
	horizon: "rgba16f", // relief with shadowing: 8 horizon angles, 2 layers
};
