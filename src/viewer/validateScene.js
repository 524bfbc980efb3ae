import { Validator } from "@cfworker/json-schema";
import sceneSchema from "../../schemas/scene.schema.json";
import { checkUrlScheme } from "../material/checkUrlScheme.js";
import { validateSceneValues } from "./validateSceneValues.js";

// validate* (validateManifest, validateScene, validateArgs): a JSON document against its schema
// in schemas/, and what the schema cannot say about the document. check* (checkFile,
// checkMaterial): decoded data against the manifest that describes it (sizes, checksums, value
// ranges).
//
// Interpreted, not compiled to code: runs under a strict Content-Security-Policy.
const validator = new Validator(sceneSchema, "7");

/** The scene format version this viewer writes (docs/scene.md); it reads READ_VERSIONS. */
export const SCENE_VERSION = 2;
export const READ_VERSIONS = Object.freeze([1, 2]);
/** What version 1 lacks (issue 15): the lighting fields. */
const VERSION_2_FIELDS = ["environment", "exposure", "toneMapping", "shadow"];

/**
 * The validator of one piece of the scene schema (a property's or a definition's schema), which
 * may refer to the schema's definitions. The pieces are copies: the validator marks the schema
 * objects it reads with their base URI, and a piece must resolve "#/definitions/…" against itself,
 * not against the scene schema's $id.
 */
export function schemaPiece(select) {
	const { $id: _id, ...copy } = JSON.parse(JSON.stringify(sceneSchema));
	return new Validator({ ...select(copy), definitions: copy.definitions }, "7");
}

/** The field and message of a failed validation: the last error is the most specific. */
export function firstFailure(result) {
	const error = result.errors[result.errors.length - 1];
	const field = error.instanceLocation.replace(/^#\/?/, "");
	// cfworker reports an additional property as a failed `false` schema.
	const unknown = error.keyword === "false" || error.error.startsWith("False boolean schema");
	return { field, message: unknown ? "unknown field" : error.error };
}

const knobsValidator = schemaPiece((schema) => schema.definitions.knobs);

/** Throws an Error naming `where` and the field unless `knobs` are knobs (src/material/knobs.js). */
export function validateKnobs(knobs, where = "knobs") {
	const result = knobsValidator.validate(knobs);
	if (result.valid) return knobs;
	const { field, message } = firstFailure(result);
	throw new Error(`${where}: ${field ? `field ${field}: ` : ""}${message}`);
}

/** A version 1 scene has none of version 2's lighting fields (they would be silently new). */
function checkVersion1(document, where) {
	const later = (field) => {
		throw new Error(
			`${where}: field ${field}: a version 2 field; the scene says version 1 (make it version 2)`,
		);
	};
	for (const field of VERSION_2_FIELDS) if (document[field] !== undefined) later(field);
	if (document.background !== undefined && !document.background.startsWith("#")) later("background");
	document.lights?.forEach((l, i) => {
		if (l.castShadow !== undefined) later(`lights/${i}/castShadow`);
	});
}

/**
 * Checks a scene description (schemas/scene.schema.json) and what the schema cannot say: that its
 * assignments (and their alternatives) refer to models and materials it declares, with unique
 * ids, that it does not give the same knobs in an older form and the current one, that its URLs
 * are relative or http(s) (whatever the case of the scheme: src/material/checkUrlScheme.js) and
 * that its numbers are within the viewer's limits (src/viewer/validateSceneValues.js). Returns the
 * document; throws an Error that names `where` and the field.
 */
export function validateScene(document, where = "scene") {
	if (document?.format === "spmm-scene" && !READ_VERSIONS.includes(document.version)) {
		throw new Error(
			`${where}: field version: ${JSON.stringify(document.version)} is not supported; this viewer reads versions ${READ_VERSIONS.join(" and ")}`,
		);
	}
	const result = validator.validate(document);
	if (!result.valid) {
		const { field, message } = firstFailure(result);
		throw new Error(`${where}: field ${field || "(root)"}: ${message}`);
	}
	if (document.version === 1) checkVersion1(document, where);
	for (const kind of ["models", "materials"]) {
		const seen = new Set();
		document[kind].forEach((entry, i) => {
			checkUrlScheme(entry.url, `${where}: field ${kind}/${i}/url`);
			if (seen.has(entry.id)) throw new Error(`${where}: field ${kind}/${i}/id: ${entry.id} is used twice`);
			seen.add(entry.id);
		});
	}
	const models = new Set(document.models.map((m) => m.id));
	const materials = new Set(document.materials.map((m) => m.id));
	document.assignments.forEach((a, i) => {
		if (!models.has(a.model)) throw new Error(`${where}: field assignments/${i}/model: no model ${a.model}`);
		if (!materials.has(a.material))
			throw new Error(`${where}: field assignments/${i}/material: no material ${a.material}`);
		// A shopper's choices (issue 16) are materials the scene declares, fetched when chosen.
		a.alternatives?.forEach((id, j) => {
			if (!materials.has(id))
				throw new Error(
					`${where}: field assignments/${i}/alternatives/${j}: no material ${id} among the scene's materials`,
				);
		});
	});
	if (typeof document.quality === "object" && document.knobs) {
		throw new Error(
			`${where}: field knobs: the scene gives knobs as quality too (the older form); give them in one place`,
		);
	}
	document.materials.forEach((m, i) => {
		if (m.families && m.knobs?.families) {
			throw new Error(
				`${where}: field materials/${i}/families: the older form of knobs.families, given with it; give one`,
			);
		}
	});
	return validateSceneValues(document, where);
}
