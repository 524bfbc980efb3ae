import { DataTexture, FloatType, NearestFilter, RGFormat } from "three";

/** Texels per row; shaders/reprojection.glsl reads texel i at (i % 256, i / 256), as the tables. */
export const POINTS_WIDTH = 256;

// numpy's np.radians multiplies by this one constant: the same rounding as the tool's.
const RADIANS_PER_DEGREE = Math.PI / 180;

/**
 * The measured directions of a direction set as the (x, y) of their unit vectors, for relief
 * method "reprojection" (issue 14; docs/format.md, "Relief"): shaders/reprojection.glsl reads
 * view direction i's texel at (i % 256, i / 256) and rebuilds z = sqrt(max(0, 1 − x² − y²)), to
 * shift the surface point back along each of the pixel's three measured view vertices.
 *
 * anglesDeg (θ from the normal, φ from +x toward +y, degrees) become (sin θ cos φ, sin θ sin φ)
 * in float64, then float32: the tool's unit vectors (spmm.core.directions.spherical_to_cartesian,
 * which spmm.io.directions_file.parse_directions applies to the same angles). The rows are
 * min(256, N) texels wide (POINTS_WIDTH), ⌈N / 256⌉ high; texels past N
 * are 0.
 *
 * @param {number[][]} anglesDeg - [θ, φ] per direction, a validated direction set's
 * @returns {{count: number, width: number, height: number, data: Float32Array}}
 */
export function viewPoints(anglesDeg) {
	const count = anglesDeg.length;
	const width = Math.min(POINTS_WIDTH, count);
	const height = Math.ceil(count / POINTS_WIDTH);
	const data = new Float32Array(width * height * 2);
	anglesDeg.forEach(([theta, phi], i) => {
		const [t, p] = [theta, phi].map((a) => a * RADIANS_PER_DEGREE);
		data[i * 2] = Math.sin(t) * Math.cos(p);
		data[i * 2 + 1] = Math.sin(t) * Math.sin(p);
	});
	return { count, width, height, data };
}

/** The RG32F texture of viewPoints (FloatType, RGFormat), nearest, no mipmaps: uniform spmmViewPoints. */
export function viewPointsTexture(points) {
	const texture = new DataTexture(points.data, points.width, points.height, RGFormat, FloatType);
	texture.minFilter = texture.magFilter = NearestFilter;
	texture.generateMipmaps = false;
	texture.needsUpdate = true;
	return texture;
}
