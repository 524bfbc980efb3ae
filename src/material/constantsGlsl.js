/**
 * The shaders' copy of the shared constants: the text of the shader file "constants.glsl",
 * generated from schemas/constants.json (src/material/shaderLibrary.js adds it to the shader
 * files; no such file exists on disk, so it cannot drift from the JSON).
 *
 * Defines, in terms of the JSON:
 * - SPMM_LOBE_<FAMILY>: the family's index in lobeFamilies, its id in the lobe table;
 * - SPMM_<FAMILY>_<PARAMETER>_MIN and _MAX: the parameter's bounds, as GLSL float literals;
 * - SPMM_LOBE_TABLE_WIDTH, SPMM_TEXELS_PER_LOBE, SPMM_LOBES_PER_ROW: the lobe table's layout;
 * - SPMM_MAX_LOBES_PER_TEXEL, SPMM_MAX_LIGHTS: the most lobes a texel and lights a scene hold;
 * - SPMM_MAX_ANISOTROPY: sampling.maxAnisotropy, the most major / minor of a stochastic filter's
 *   footprint (shaders/texel_select.glsl), as a float literal.
 *
 * @param {object} constants - the parsed schemas/constants.json
 * @returns {string}
 */
export function constantsGlsl(constants) {
	const lines = [
		"// Generated from schemas/constants.json by src/material/constantsGlsl.js.",
		"// Lobe family ids: a family's index in lobeFamilies, the family value of the lobe table.",
	];
	const families = constants.lobeFamilies;
	if (!Array.isArray(families) || families.length === 0) {
		throw new Error("schemas/constants.json: lobeFamilies must be a non-empty array");
	}
	families.forEach((family, id) => {
		lines.push(`#define SPMM_LOBE_${identifier(family.name, `lobeFamilies[${id}].name`)} ${id}`);
	});
	lines.push("// Parameter bounds, inclusive.");
	families.forEach((family, id) => {
		const name = identifier(family.name, `lobeFamilies[${id}].name`);
		family.parameters.forEach((parameter, k) => {
			const where = `lobeFamilies[${id}].parameters[${k}]`;
			const stem = `SPMM_${name}_${identifier(parameter.name, `${where}.name`)}`;
			lines.push(`#define ${stem}_MIN ${floatLiteral(parameter.min, `${where}.min`)}`);
			lines.push(`#define ${stem}_MAX ${floatLiteral(parameter.max, `${where}.max`)}`);
		});
	});
	const table = constants.lobeTable;
	const width = integer(table.width, "lobeTable.width");
	const perLobe = integer(table.texelsPerLobe, "lobeTable.texelsPerLobe");
	if (width % perLobe !== 0) {
		throw new Error("schemas/constants.json: lobeTable.width must be a multiple of lobeTable.texelsPerLobe");
	}
	lines.push(
		"// The lobe table: texelsPerLobe texels a lobe, width texels a row; the most lobes a texel",
		"// and the most lights a scene holds.",
		`#define SPMM_LOBE_TABLE_WIDTH ${width}`,
		`#define SPMM_TEXELS_PER_LOBE ${perLobe}`,
		`#define SPMM_LOBES_PER_ROW ${width / perLobe}`,
		`#define SPMM_MAX_LOBES_PER_TEXEL ${integer(constants.maxLobesPerTexel, "maxLobesPerTexel")}`,
		`#define SPMM_MAX_LIGHTS ${integer(constants.maxLights, "maxLights")}`,
		"// The footprint's major axis is at most this many times its minor axis (issue 13).",
		`#define SPMM_MAX_ANISOTROPY ${floatLiteral(integer(constants.sampling?.maxAnisotropy, "sampling.maxAnisotropy"), "sampling.maxAnisotropy")}`,
		"",
	);
	return lines.join("\n");
}

function identifier(name, where) {
	if (typeof name !== "string" || !/^[a-z][a-z0-9_]*$/.test(name)) {
		throw new Error(
			`schemas/constants.json: ${where} must be a lower-case identifier, got ${JSON.stringify(name)}`,
		);
	}
	return name.toUpperCase();
}

function integer(value, where) {
	if (!Number.isSafeInteger(value) || value < 1) {
		throw new Error(
			`schemas/constants.json: ${where} must be a positive integer, got ${JSON.stringify(value)}`,
		);
	}
	return value;
}

/** A GLSL ES 3.00 float literal of a finite number; negative ones in parentheses. */
function floatLiteral(value, where) {
	if (typeof value !== "number" || !Number.isFinite(value)) {
		throw new Error(`schemas/constants.json: ${where} must be a finite number, got ${JSON.stringify(value)}`);
	}
	const text = String(Math.abs(value));
	const literal = /[.e]/.test(text) ? text : `${text}.0`;
	return value < 0 ? `(-${literal})` : literal;
}
