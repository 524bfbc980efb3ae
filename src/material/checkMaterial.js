import { DataUtils } from "three";
import { LOBE_FAMILIES, LOBE_TABLE_WIDTH, LOBES_PER_ROW, TEXELS_PER_LOBE } from "./constants.js";
import { firstNonFinite } from "./firstNonFinite.js";
import { materialLevels, residualLayers, validateLevels } from "./materialLevels.js";
import { TEXTURE_FORMATS, TEXTURE_ROLES } from "./textureFormats.js";

// check* (checkFile, checkMaterial): decoded data against the manifest that describes it (sizes,
// checksums, value ranges). validate* (validateManifest, validateScene, validateArgs): a JSON
// document against its schema in schemas/, and what the schema cannot say about the document.

/**
 * Checks that a validated manifest (version 2) and its decoded textures fit together: every
 * texture's format and size, the layer counts that the model implies, and the integer contents
 * the shader indexes with (cluster ids, lobe counts, table indices, family ids). The lobe table
 * holds TEXELS_PER_LOBE RGBA16F texels a lobe, LOBE_TABLE_WIDTH texels a row, the family id in
 * the first channel of a lobe's first texel (docs/format.md). Every half float (lobe table,
 * residual, LPCA) must be finite, as the tool refuses to pack NaN and infinities: the shader would
 * render them black without an error. With pyramid levels (manifest field levels) the texels,
 * lobes and lpca textures are atlases of the manifest's textures.texels size, the residual holds
 * every level's layers, and each level's texels are checked against its own clusters and lobes.
 * The relief's textures (issue 14; manifest field relief) are level 0 alone, texels.width ×
 * texels.height whatever the pyramid: the height (r16f) with every height finite, ≥ 0 and at
 * most relief.heightMax (the march starts there and ends at 0), the horizon (rgba16f, 2 layers).
 * Throws an Error naming the file and the field.
 *
 * @param {object} manifest
 * @param {Record<string, {width: number, height: number, layers: number, format: string,
 *   data: Uint8Array|Uint16Array}>} textures - decoded, by role
 * @param {number} lightCount
 * @param {number} viewCount
 */
export function checkMaterial(manifest, textures, lightCount, viewCount) {
	const { width, height } = manifest.levels ? manifest.textures.texels : manifest.texels;
	const model = manifest.model;
	validateLevels(manifest, ""); // the loader's message names the manifest
	const levels = materialLevels(manifest);
	const k = model.lpcaComponents;
	const spec = (role) => manifest.textures[role];
	const fail = (role, message) => {
		throw new Error(`${spec(role)?.file ?? role}: ${message}`);
	};
	const expected = {
		texels: [width, height, 0],
		lobes: [width, height, model.maxLobes],
		lobeTable: [LOBE_TABLE_WIDTH, Math.ceil(model.lobeTableSize / LOBES_PER_ROW), 0],
		residual: model.residual === "none" ? null : [viewCount, lightCount, residualLayers(levels)],
		lpca: k === 0 ? null : [width, height, Math.ceil(k / 4)],
	};
	for (const [role, size] of Object.entries(expected)) {
		const texture = textures[role];
		if (!size) {
			if (texture || spec(role))
				fail(role, `present, but the model (residual ${model.residual}, K = ${k}) has none`);
			continue;
		}
		if (!texture) throw new Error(`field textures/${role}: missing; the model needs it`);
		if (texture.format !== TEXTURE_ROLES[role])
			fail(role, `format ${texture.format}, expected ${TEXTURE_ROLES[role]}`);
		const [w, h, layers] = size;
		if (texture.width !== w || texture.height !== h || texture.layers !== layers) {
			fail(
				role,
				`${texture.width}×${texture.height} with ${texture.layers} layers, expected ${w}×${h} with ${layers} ` +
					`(texels ${width}×${height}${manifest.levels ? `, an atlas of ${levels.length} levels` : ""}, ` +
					`${manifest.clusters} clusters, ${lightCount} lights, ${viewCount} views, ` +
					`maxLobes ${model.maxLobes}, lobeTableSize ${model.lobeTableSize}, K = ${k})`,
			);
		}
	}
	checkRelief(manifest, textures, fail);
	for (const [role, texture] of Object.entries(textures)) {
		if (!texture || !["rgba16f", "rgb16f", "r16f"].includes(texture.format)) continue;
		const bad = firstNonFinite(texture.data);
		if (bad) {
			const channels = TEXTURE_FORMATS[texture.format].channels;
			fail(
				role,
				`texture ${role}: value ${bad.index} (texel ${Math.floor(bad.index / channels)}, channel ` +
					`${bad.index % channels}) is ${bad.value}; every half float must be finite`,
			);
		}
	}
	const texels = textures.texels.data;
	for (let i = 0; i < texels.length; i += 2) {
		if (texels[i] >= manifest.clusters)
			fail("texels", `texel ${i / 2} has cluster ${texels[i]} of ${manifest.clusters}`);
		if (texels[i + 1] > model.maxLobes)
			fail("texels", `texel ${i / 2} has ${texels[i + 1]} lobes, maxLobes is ${model.maxLobes}`);
	}
	// Cluster ids are level-local: each level's texels against its own clusters and lobes.
	for (const level of manifest.levels ? levels : []) {
		for (let y = level.y; y < level.y + level.height; y++) {
			for (let x = level.x; x < level.x + level.width; x++) {
				const i = 2 * (y * width + x);
				const where = `texel (${x}, ${y}) of level ${level.level} (field levels/${level.level})`;
				if (texels[i] >= level.clusters)
					fail("texels", `${where} has cluster ${texels[i]} of ${level.clusters}`);
				if (texels[i + 1] > level.maxLobes)
					fail("texels", `${where} has ${texels[i + 1]} lobes, the level's maxLobes is ${level.maxLobes}`);
			}
		}
	}
	const lobes = textures.lobes.data;
	for (let i = 3; i < lobes.length; i += 4) {
		if (lobes[i] >= model.lobeTableSize) {
			fail("lobes", `slot ${(i - 3) / 4} refers to lobe ${lobes[i]} of ${model.lobeTableSize}`);
		}
	}
	const table = textures.lobeTable.data;
	const valuesPerLobe = TEXELS_PER_LOBE * 4;
	for (let j = 0; j < model.lobeTableSize; j++) {
		const family = DataUtils.fromHalfFloat(table[j * valuesPerLobe]);
		if (!Number.isInteger(family) || family < 0 || family >= LOBE_FAMILIES.length) {
			fail("lobeTable", `lobe ${j} has family id ${family}`);
		}
	}
}

/** The relief's textures against field relief and the level-0 size (issue 14). */
function checkRelief(manifest, textures, fail) {
	const relief = manifest.relief;
	const { width, height } = manifest.texels;
	for (const [role, layers, needed] of [
		["height", 0, Boolean(relief)],
		["horizon", 2, Boolean(relief?.shadowing)],
	]) {
		const texture = textures[role];
		if (!texture) {
			if (needed) throw new Error(`field textures/${role}: missing; field relief needs it`);
			continue;
		}
		if (!needed) fail(role, `present, but field relief ${relief ? "has shadowing false" : "is absent"}`);
		if (texture.format !== TEXTURE_ROLES[role])
			fail(role, `format ${texture.format}, expected ${TEXTURE_ROLES[role]}`);
		if (texture.width !== width || texture.height !== height || texture.layers !== layers)
			fail(
				role,
				`${texture.width}×${texture.height} with ${texture.layers} layers, expected level 0's ` +
					`${width}×${height} with ${layers} (field texels)`,
			);
	}
	const heights = textures.height?.data;
	for (let i = 0; heights && i < heights.length; i++) {
		const h = DataUtils.fromHalfFloat(heights[i]);
		// NaN and infinities are named by the finite check that follows.
		if (Number.isFinite(h) && (h < 0 || h > relief.heightMax))
			fail(
				"height",
				`texel (${i % width}, ${Math.floor(i / width)}) has height ${h}, outside 0 … ` +
					`${relief.heightMax} (field relief/heightMax)`,
			);
	}
}
