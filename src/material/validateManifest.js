import { Validator } from "@cfworker/json-schema";
import directionsSchema from "../../schemas/directions.schema.json";
import manifestSchema from "../../schemas/manifest.schema.json";
import { MANIFEST_VERSION } from "./constants.js";
import { validateRelief } from "./validateRelief.js";

// validate* (validateManifest, validateScene, validateArgs): a JSON document against its schema
// in schemas/, and what the schema cannot say about the document. check* (checkFile,
// checkMaterial): decoded data against the manifest that describes it (sizes, checksums, value
// ranges).
//
// These are the schema files the Python tool checks its output against before writing, so the
// viewer accepts exactly what the tool writes. The validator interprets the schema (no code
// generation), so it runs under a strict Content-Security-Policy.
const validators = {
	manifest: new Validator(manifestSchema, "7"),
	directions: new Validator(directionsSchema, "7"),
};

function check(kind, document, where) {
	const result = validators[kind].validate(document);
	if (result.valid) return document;
	// The deepest error says the most: cfworker lists the enclosing ones first.
	const error = result.errors[result.errors.length - 1];
	const field = error.instanceLocation.replace(/^#\/?/, "") || "(root)";
	throw new Error(`${where}: field ${field}: ${error.error}`);
}

/** The manifest version this viewer reads (docs/format.md; schemas/constants.json). */
export { MANIFEST_VERSION };

/**
 * Throws an Error naming `where` and the failing field unless `document` is a valid manifest:
 * the schema, then the relief's cross-field rules (src/material/validateRelief.js, issue 14).
 */
export function validateManifest(document, where = "manifest") {
	if (document?.format === "spmm-material" && document.version !== MANIFEST_VERSION) {
		throw new Error(
			`${where}: field version: ${JSON.stringify(document.version)} is not supported; this viewer reads ` +
				`version ${MANIFEST_VERSION} (re-pack the model with \`spmm pack\`)`,
		);
	}
	return validateRelief(check("manifest", document, where), where);
}

/** Throws an Error naming `where` and the failing field unless `document` is a direction set. */
export function validateDirections(document, where = "directions") {
	return check("directions", document, where);
}
