import {
	ClampToEdgeWrapping,
	DataTexture,
	EquirectangularReflectionMapping,
	FloatType,
	LinearFilter,
	LinearSRGBColorSpace,
	RepeatWrapping,
	RGBAFormat,
} from "three";

/**
 * The equirectangular texture of a parsed environment (src/environment/parseEnvironment.js),
 * for PMREMGenerator.fromEquirectangular and scene.background (issue 15).
 *
 * The map's rows are from the top; flipY uploads them bottom-up, so row 0 lands at v = 1, where
 * three's equirectUv puts +y (as three's HDRLoader does with the rows it returns). u wraps
 * (RepeatWrapping): the map is periodic in azimuth, so linear filtering across the φ = ±π seam
 * blends its two sides instead of clamping; v clamps at the poles. No mipmaps: PMREM makes its
 * own prefiltered levels. The texture shares `map.data` (no copy).
 *
 * @param {{width: number, height: number, data: Float32Array}} map linear RGBA, rows from the top
 * @returns {DataTexture}
 */
export function environmentTexture(map) {
	const texture = new DataTexture(
		map.data,
		map.width,
		map.height,
		RGBAFormat,
		FloatType,
		EquirectangularReflectionMapping,
		RepeatWrapping,
		ClampToEdgeWrapping,
		LinearFilter,
		LinearFilter,
	);
	texture.colorSpace = LinearSRGBColorSpace;
	texture.generateMipmaps = false;
	texture.flipY = true;
	texture.needsUpdate = true;
	return texture;
}
