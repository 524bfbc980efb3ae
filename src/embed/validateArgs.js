import sceneSchema from "../../schemas/scene.schema.json";
import { readHotspot } from "../element/readHotspot.js";
import { checkUrlScheme } from "../material/checkUrlScheme.js";
import { EDIT_NAMES } from "../material/knobs.js";
import { EASINGS } from "../viewer/cameraMath.js";
import { LIGHTING_FIELDS } from "../viewer/validateLighting.js";
import { firstFailure, schemaPiece, validateScene } from "../viewer/validateScene.js";
import { validateCamera, validateLight, validatePlacement } from "../viewer/validateSceneValues.js";
import { ProtocolError } from "./ProtocolError.js";
import { isArrayBuffer, isPlainObject } from "./plainData.js";

// validate* (validateManifest, validateScene, validateArgs): a JSON document against its schema
// in schemas/, and what the schema cannot say about the document. check* (checkFile,
// checkMaterial): decoded data against the manifest that describes it.
//
// The commands of embed.html's postMessage protocol and the viewer API (docs/embedding.md,
// "Commands") and each one's argument schema. The schemas are pieces of the scene schema
// (schemas/scene.schema.json), so a command accepts exactly what a scene file would hold in the
// same place. No DOM and no WebGL, so it runs under Node in the unit tests.

/** The commands, in the order the ready message lists them. */
export const COMMANDS = Object.freeze([
	"loadScene",
	"loadModel",
	"loadMaterial",
	"assignMaterial",
	"setCamera",
	"setLights",
	"setLighting",
	"setQuality",
	"setKnobs",
	"setSamples",
	"editMaterial",
	"screenshot",
	"getStats",
	"getScene",
	// Version 2 (issue 17).
	"getCamera",
	"getMaterialList",
	"setBackground",
	"removeModel",
	"addHotspot",
	"removeHotspot",
]);

/** The types a screenshot may be written as (toBlob's mimeType; issue 17). */
export const SCREENSHOT_TYPES = Object.freeze(["image/png", "image/jpeg", "image/webp"]);

/** The longest animated camera move a command may ask for (ms). */
export const MAX_MOVE_MS = 10_000;

/** Largest model sent as bytes (64 MiB); a bigger one is refused before it is parsed. */
export const MAX_BYTES = 64 * 1024 * 1024;

/** The knobs a scene may give (the schema's, filter and pyramid of issue 13 among them). */
const SCHEMA_KNOB_NAMES = Object.freeze(Object.keys(sceneSchema.definitions.knobs.properties));

const MAX_DEPTH = 16; // nesting of objects and arrays in args
const MAX_NODES = 20_000; // values in args (a full scene of 64 models and materials has about 3,000)

const badArgs = (command, message) => new ProtocolError("bad-args", `${command}: ${message}`);

const only = (properties, required = []) => ({
	type: "object",
	required,
	additionalProperties: false,
	properties,
});
const material = (schema) => schema.properties.materials.items;

const SCHEMAS = {
	loadModel: schemaPiece((s) => ({ ...s.properties.models.items, required: ["id"] })),
	loadMaterial: schemaPiece(material),
	assignMaterial: schemaPiece((s) => s.properties.assignments.items),
	// A scene's camera, and durationMs: an animated move (src/viewer/CameraRig.js; issue 16).
	setCamera: schemaPiece((s) => ({
		...s.properties.camera,
		properties: {
			...s.properties.camera.properties,
			durationMs: { type: "number", minimum: 0, maximum: MAX_MOVE_MS },
			easing: { enum: Object.keys(EASINGS) },
		},
	})),
	setLights: schemaPiece((s) => only({ lights: s.properties.lights }, ["lights"])),
	setQuality: schemaPiece((s) => only({ quality: s.properties.quality }, ["quality"])),
	// The lighting fields of issue 15 (src/viewer/validateLighting.js), any of them.
	setLighting: schemaPiece((s) =>
		only(Object.fromEntries(LIGHTING_FIELDS.map((name) => [name, s.properties[name]]))),
	),
	setKnobs: schemaPiece((s) =>
		only({ material: { $ref: "#/definitions/id" }, ...s.definitions.knobs.properties }),
	),
	// The edits, and `families` in its older form (src/viewer/upgradeScene.js).
	editMaterial: schemaPiece((s) => {
		const { id, families, ...properties } = material(s).properties;
		const edits = Object.fromEntries(EDIT_NAMES.map((name) => [name, properties[name]]));
		return only({ id, ...edits, families }, ["id"]);
	}),
	// samples: of the converged picture it shows (default: the viewer's; docs/rendering.md); the
	// file's type and quality, 16 bits (PNG only) and a transparent background (issue 17).
	screenshot: schemaPiece((s) =>
		only({
			...s.properties.canvas.properties,
			samples: s.properties.samples,
			mimeType: { enum: SCREENSHOT_TYPES },
			quality: { type: "number", minimum: 0, maximum: 1 },
			bitDepth: { enum: [8, 16] },
			transparent: { type: "boolean" },
		}),
	),
	setBackground: schemaPiece((s) => only({ background: s.properties.background }, ["background"])),
	id: schemaPiece((s) => only({ id: s.definitions.id }, ["id"])),
	setSamples: schemaPiece((s) =>
		only({ samples: s.properties.samples, frameBudgetMs: s.properties.frameBudgetMs }),
	),
	none: schemaPiece(() => only({})),
	url: schemaPiece(() => ({ $ref: "#/definitions/url" })),
};

/** `at` names the value when it is one field of the args (a URL). */
function validatePiece(command, validator, value, at = "") {
	const result = validator.validate(value);
	if (result.valid) return;
	const failure = firstFailure(result);
	const field = [at, failure.field].filter(Boolean).join("/") || "(root)";
	if (failure.message === "unknown field") throw badArgs(command, `unknown field ${field}`);
	throw badArgs(command, `field ${field}: ${failure.message}`);
}

/**
 * Refuses what JSON could not hold but a structured clone can: NaN and infinities, Dates, Maps,
 * typed arrays, cycles (through the depth limit), and more values than any scene has. `allow` lets
 * one top-level key through unchecked (the model's bytes).
 */
function refuseNonJSON(command, value, { allow } = {}) {
	let nodes = 0;
	const walk = (v, path, depth) => {
		if (++nodes > MAX_NODES) throw badArgs(command, `more than ${MAX_NODES} values`);
		if (depth > MAX_DEPTH) throw badArgs(command, `nested deeper than ${MAX_DEPTH} at ${path}`);
		if (typeof v === "number") {
			if (!Number.isFinite(v)) throw badArgs(command, `field ${path}: ${v} is not a finite number`);
			return;
		}
		if (v === null || typeof v === "string" || typeof v === "boolean") return;
		if (Array.isArray(v)) {
			for (let i = 0; i < v.length; i++) walk(v[i], path ? `${path}/${i}` : String(i), depth + 1);
			return;
		}
		if (!isPlainObject(v)) throw badArgs(command, `field ${path || "(root)"}: not JSON data`);
		for (const [k, x] of Object.entries(v)) {
			if (depth === 0 && k === allow) continue;
			walk(x, path ? `${path}/${k}` : k, depth + 1);
		}
	};
	walk(value, "", 0);
}

/**
 * Absolute URLs must be http(s), whatever the case of the scheme; relative ones resolve against
 * the page (or the scene file).
 */
function validateUrl(command, url, field = "url") {
	validatePiece(command, SCHEMAS.url, url, field);
	asBadArgs(command, () => checkUrlScheme(url, `field ${field}`));
}

/** Runs `check`, turning its Error into bad-args for `command`. */
function asBadArgs(command, check) {
	try {
		check();
	} catch (error) {
		throw badArgs(command, error.message);
	}
}

// The numbers the schema cannot bound (src/viewer/validateSceneValues.js), per command.
const VALUE_CHECKS = {
	assignMaterial: (args) => validatePlacement({ scale: args.scale }, ""),
	setCamera: (args) => validateCamera(args, ""),
	setLights: (args) =>
		args.lights.forEach((l, i) => {
			validateLight(l, `lights/${i}`);
		}),
	setQuality: () => {},
	screenshot: (args) => {
		const type = args.mimeType ?? "image/png";
		if (args.bitDepth === 16 && type !== "image/png")
			throw new Error(`field bitDepth: 16 bits only with image/png, not ${type}`);
		if (args.transparent && type === "image/jpeg") throw new Error("field transparent: JPEG has no alpha");
		if (args.quality !== undefined && type === "image/png")
			throw new Error("field quality: for image/jpeg and image/webp; PNG is lossless");
	},
	setBackground: () => {},
};

function exactlyOne(command, args, a, b) {
	if ((args[a] === undefined) === (args[b] === undefined)) {
		throw badArgs(command, `give exactly one of ${a} and ${b}`);
	}
}

/** `accepted` may hold more names than the message lists (older forms). */
function atLeastOne(command, args, names, what, accepted = names) {
	if (!accepted.some((name) => args[name] !== undefined)) {
		throw badArgs(command, `give at least one ${what}: ${names.join(", ")}`);
	}
}

/** Copies typed views of bytes to an ArrayBuffer of their own; refuses anything else. */
function modelBytes(command, bytes) {
	let buffer = bytes;
	if (ArrayBuffer.isView(bytes) && isArrayBuffer(bytes.buffer)) {
		buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
	}
	if (!isArrayBuffer(buffer)) throw badArgs(command, "field bytes: not an ArrayBuffer");
	if (buffer.byteLength === 0) throw badArgs(command, "field bytes: empty (a transferred buffer?)");
	if (buffer.byteLength > MAX_BYTES) {
		throw badArgs(command, `field bytes: ${buffer.byteLength} bytes; at most ${MAX_BYTES}`);
	}
	return buffer;
}

// One validation per command: each returns the arguments the viewer API gets, or throws bad-args.
const VALIDATIONS = {
	loadScene(args) {
		refuseNonJSON("loadScene", args);
		const { scene, url, baseUrl, ...rest } = args;
		if (Object.keys(rest).length) throw badArgs("loadScene", `unknown field ${Object.keys(rest)[0]}`);
		exactlyOne("loadScene", args, "scene", "url");
		if (url !== undefined) {
			if (baseUrl !== undefined) throw badArgs("loadScene", "baseUrl goes with scene, not url");
			validateUrl("loadScene", url);
			return { url };
		}
		if (baseUrl !== undefined) validateUrl("loadScene", baseUrl, "baseUrl");
		try {
			validateScene(scene, "scene");
		} catch (error) {
			throw badArgs("loadScene", error.message);
		}
		return { scene, ...(baseUrl !== undefined ? { baseUrl } : {}) };
	},
	loadModel(args) {
		refuseNonJSON("loadModel", args, { allow: "bytes" });
		const { bytes, ...rest } = args;
		validatePiece("loadModel", SCHEMAS.loadModel, rest);
		asBadArgs("loadModel", () => validatePlacement(rest, ""));
		exactlyOne("loadModel", args, "url", "bytes");
		if (rest.url !== undefined) validateUrl("loadModel", rest.url);
		return bytes === undefined ? rest : { ...rest, bytes: modelBytes("loadModel", bytes) };
	},
	loadMaterial(args) {
		refuseNonJSON("loadMaterial", args);
		validatePiece("loadMaterial", SCHEMAS.loadMaterial, args);
		validateUrl("loadMaterial", args.url);
		if (args.families && args.knobs?.families) {
			throw badArgs(
				"loadMaterial",
				"field families: the older form of knobs.families, given with it; give one",
			);
		}
		return args;
	},
	setKnobs(args) {
		refuseNonJSON("setKnobs", args);
		validatePiece("setKnobs", SCHEMAS.setKnobs, args);
		atLeastOne("setKnobs", args, SCHEMA_KNOB_NAMES, "knob");
		return args;
	},
	setSamples(args) {
		refuseNonJSON("setSamples", args);
		validatePiece("setSamples", SCHEMAS.setSamples, args);
		atLeastOne("setSamples", args, ["samples", "frameBudgetMs"], "setting");
		return args;
	},
	setLighting(args) {
		refuseNonJSON("setLighting", args);
		validatePiece("setLighting", SCHEMAS.setLighting, args);
		atLeastOne("setLighting", args, LIGHTING_FIELDS, "lighting field");
		if (args.environment?.url !== undefined)
			validateUrl("setLighting", args.environment.url, "environment/url");
		return args;
	},
	editMaterial(args) {
		refuseNonJSON("editMaterial", args);
		validatePiece("editMaterial", SCHEMAS.editMaterial, args);
		atLeastOne("editMaterial", args, EDIT_NAMES, "edit", [...EDIT_NAMES, "families"]);
		return args;
	},
};
VALIDATIONS.addHotspot = (args) => {
	refuseNonJSON("addHotspot", args);
	try {
		readHotspot(args, "addHotspot"); // its messages name the command and the field
	} catch (error) {
		throw new ProtocolError("bad-args", error.message);
	}
	return args;
};
for (const name of ["removeModel", "removeHotspot"]) {
	VALIDATIONS[name] = (args) => {
		refuseNonJSON(name, args);
		validatePiece(name, SCHEMAS.id, args);
		return args;
	};
}
for (const name of [
	"assignMaterial",
	"setCamera",
	"setLights",
	"setQuality",
	"screenshot",
	"setBackground",
]) {
	VALIDATIONS[name] = (args) => {
		refuseNonJSON(name, args);
		validatePiece(name, SCHEMAS[name], args);
		asBadArgs(name, () => VALUE_CHECKS[name](args));
		return args;
	};
}
for (const name of ["getStats", "getScene", "getCamera", "getMaterialList"]) {
	VALIDATIONS[name] = (args) => {
		validatePiece(name, SCHEMAS.none, args);
		return args;
	};
}

/**
 * The arguments of `command`, validated: types, ranges and sizes as in the scene schema, no
 * unknown fields. Missing args count as {}. Throws a ProtocolError (unknown-command or bad-args).
 */
export function validateArgs(command, args = {}) {
	if (!Object.hasOwn(VALIDATIONS, command)) {
		throw new ProtocolError("unknown-command", `unknown command ${String(command).slice(0, 64)}`);
	}
	if (!isPlainObject(args)) throw badArgs(command, "args must be an object");
	return VALIDATIONS[command](args);
}
