import { DIRECTIONS_VERSION } from "./constants.js";
import { validateDirections } from "./validateManifest.js";
import { viewPoints } from "./viewPoints.js";

const FLOATS_PER_TRIANGLE = 16;

/** The direction-set version this viewer reads (schemas/constants.json). */
export { DIRECTIONS_VERSION };
/** Texels per row of a direction table; shaders/interpolation.glsl reads texel i at (i % 256, i / 256). */
export const TABLE_WIDTH = 256;

/**
 * One RGBA32F table per direction set, for shaders/interpolation.glsl, from a direction-set
 * document (schemas/directions.schema.json, version 2): validated against the schema and for
 * what the schema cannot say (ids in range, hull edges, rising offsets), then laid out in sections of texels, texel i at
 * (i % TABLE_WIDTH, i / TABLE_WIDTH):
 *
 * - triangles, from texel 0: 4 texels each, the 16 floats of Silva et al. 2012, section 3.1 (T⁻¹ row major; v1, v2; v3, id1,
 *   id2; id3, 0, 0, 0);
 * - hull, from sections[0]: one texel per edge, (nx, ny, d, 0) with n·p = d on the edge; the first edge's w holds
 *   insideRadius2(hull), so that the shader skips the edges for the points inside that circle (issue 18);
 * - grid offsets, from sections[1]: the compact grid's R² + 1 offsets, 4 a texel;
 * - grid triangles, from sections[2]: its lists, 4 a texel;
 * - map, from sections[3]: ⌈K/4⌉ texels per cell holding its K candidate ids, -1 after the last.
 *
 * `sections` (the ivec4 of each set's section starts) and `shape` (the ivec3 grid resolution, map
 * resolution, K) are the shader's uniforms; a section's count is the gap to the next start.
 * `points` holds the directions' (x, y) for relief method reprojection (src/material/viewPoints.js).
 * Errors name `where` and the field.
 */
export function directionTables(doc, where = "directions") {
	if (doc?.format === "spmm-directions" && doc.version !== DIRECTIONS_VERSION) {
		throw new Error(
			`${where}: field version: direction-set version ${doc.version} is not supported; this viewer ` +
				`reads version ${DIRECTIONS_VERSION} (pack the material again with spmm pack)`,
		);
	}
	validateDirections(doc, where);
	const count = doc.anglesDeg.length;
	if (doc.triangles.length % FLOATS_PER_TRIANGLE !== 0 || doc.hull.length % 3 !== 0) {
		throw new Error(`${where}: field triangles or hull has a length that is not a whole count`);
	}
	const triangleCount = doc.triangles.length / FLOATS_PER_TRIANGLE;
	for (let t = 0; t < triangleCount; t++) {
		for (const k of [10, 11, 12]) {
			const id = doc.triangles[t * FLOATS_PER_TRIANGLE + k];
			if (!Number.isInteger(id) || id < 0 || id >= count) {
				throw new Error(`${where}: field triangles/${t} refers to direction ${id} of ${count}`);
			}
		}
	}
	const hullCount = doc.hull.length / 3;
	for (let e = 0; e < hullCount; e++) {
		if (!(doc.hull[e * 3 + 2] > 0)) {
			throw new Error(`${where}: field hull/${e} does not keep the normal direction inside`);
		}
	}
	validateCells(doc.grid, "grid", triangleCount, where);
	const map = validateCells(doc.map, "map", triangleCount, where);
	if (doc.map.candidates !== map.longest) {
		throw new Error(
			`${where}: field map/candidates is ${doc.map.candidates}, but the longest list of the map ` +
				`holds ${map.longest} triangles`,
		);
	}

	const candidates = doc.map.candidates;
	const perCell = Math.ceil(candidates / 4);
	const sections = [4 * triangleCount];
	sections.push(sections[0] + hullCount);
	sections.push(sections[1] + Math.ceil(doc.grid.offsets.length / 4));
	sections.push(sections[2] + Math.ceil(doc.grid.triangles.length / 4));
	const texels = sections[3] + map.cells * perCell;
	const height = Math.ceil(texels / TABLE_WIDTH);
	const data = new Float32Array(TABLE_WIDTH * height * 4);
	data.set(doc.triangles, 0);
	for (let e = 0; e < hullCount; e++) data.set(doc.hull.slice(e * 3, e * 3 + 3), (sections[0] + e) * 4);
	if (hullCount > 0) data[sections[0] * 4 + 3] = insideRadius2(doc.hull);
	data.set(doc.grid.offsets, sections[1] * 4);
	data.set(doc.grid.triangles, sections[2] * 4);
	data.fill(-1, sections[3] * 4, texels * 4);
	for (let c = 0; c < map.cells; c++) {
		const list = doc.map.triangles.slice(doc.map.offsets[c], doc.map.offsets[c + 1]);
		data.set(list, (sections[3] + c * perCell) * 4);
	}
	return {
		count,
		triangleCount,
		hullCount,
		width: TABLE_WIDTH,
		height,
		data,
		sections,
		shape: [doc.grid.resolution, doc.map.resolution, candidates],
		points: viewPoints(doc.anglesDeg),
	};
}

/** Points closer to the origin than this squared radius are inside the hull (hull_gauge ≤ 1).
 * The largest circle about the origin inside every edge, n·p = d at distance d / |n|, shrunk by
 * INSIDE_MARGIN so that the shader's float32 gauge of a point on it is still ≤ 1. */
export function insideRadius2(hull) {
	let r2 = Number.POSITIVE_INFINITY;
	for (let e = 0; e < hull.length; e += 3) {
		const [nx, ny, d] = [hull[e], hull[e + 1], hull[e + 2]];
		r2 = Math.min(r2, (d * d) / (nx * nx + ny * ny));
	}
	return r2 * (1 - INSIDE_MARGIN) ** 2;
}

/** The relative margin of insideRadius2: 10³ times float32's rounding of n·p / d. */
const INSIDE_MARGIN = 1e-4;

/** The checks of a grid or map object that the schema cannot express; its cell count and longest list. */
function validateCells(cells, field, triangleCount, where) {
	const { resolution, offsets, triangles } = cells;
	const count = resolution * resolution;
	if (offsets.length !== count + 1) {
		throw new Error(
			`${where}: field ${field}/offsets has ${offsets.length} entries; resolution ${resolution} ` +
				`needs ${count + 1}`,
		);
	}
	let longest = 0;
	for (let c = 0; c < count; c++) {
		const [start, end] = [offsets[c], offsets[c + 1]];
		if (end < start || (c === 0 && start !== 0) || end > triangles.length) {
			throw new Error(
				`${where}: field ${field}/offsets must rise from 0 to the length of ${field}/triangles ` +
					`(${triangles.length})`,
			);
		}
		longest = Math.max(longest, end - start);
		for (let k = start; k < end; k++) {
			if (triangles[k] >= triangleCount) {
				throw new Error(
					`${where}: field ${field}/triangles/${k} refers to triangle ${triangles[k]} of ${triangleCount}`,
				);
			}
			// The lookups return the first listed triangle that contains a point: ids must increase.
			if (k > start && triangles[k] <= triangles[k - 1]) {
				throw new Error(`${where}: field ${field}/triangles/${k} is not above the id before it`);
			}
		}
	}
	if (offsets[count] !== triangles.length) {
		throw new Error(
			`${where}: field ${field}/offsets must rise from 0 to the length of ${field}/triangles ` +
				`(${triangles.length})`,
		);
	}
	return { cells: count, longest };
}
