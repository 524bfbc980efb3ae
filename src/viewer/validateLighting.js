import { checkUrlScheme } from "../material/checkUrlScheme.js";
import { firstFailure, schemaPiece } from "./validateScene.js";

// The lighting fields of a scene (issue 15; schemas/scene.schema.json, version 2): environment,
// background, exposure, toneMapping and shadow, one at a time, for the viewer's setters and the
// embedding protocol's commands, with the errors naming the field as validateScene's do.

export const LIGHTING_FIELDS = Object.freeze([
	"environment",
	"background",
	"exposure",
	"toneMapping",
	"shadow",
]);

const lightingValidator = schemaPiece((schema) => ({
	type: "object",
	additionalProperties: false,
	properties: Object.fromEntries(LIGHTING_FIELDS.map((name) => [name, schema.properties[name]])),
}));

/**
 * Returns `fields` (any of LIGHTING_FIELDS) when they are valid; throws an Error that names
 * `where` and the field otherwise. An environment URL must be relative or http(s).
 */
export function validateLighting(fields, where) {
	const present = Object.fromEntries(Object.entries(fields).filter(([, v]) => v !== undefined));
	const result = lightingValidator.validate(present);
	if (!result.valid) {
		const { field, message } = firstFailure(result);
		throw new Error(`${where}: ${field ? `field ${field}: ` : ""}${message}`);
	}
	if (present.environment?.url !== undefined)
		checkUrlScheme(present.environment.url, `${where}: field environment/url`);
	return fields;
}
