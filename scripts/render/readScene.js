import { readFile } from "node:fs/promises";
import { join } from "node:path";
import { EXIT, fail } from "./exitCodes.js";
import { REPO } from "./renderArgs.js";
import { withoutFileText } from "./withoutFileText.js";

/** Reads and parses a scene file (or a jobs file, docs/render.md); throws RenderError(3). */
export async function readJsonFile(path, what = "scene file") {
	let text;
	try {
		text = await readFile(path, "utf8");
	} catch (error) {
		fail(EXIT.scene, `${path}: cannot read the ${what} (${error.code ?? error.message})`);
	}
	try {
		return JSON.parse(text);
	} catch (error) {
		fail(EXIT.scene, `${path}: not valid JSON (${withoutFileText(error.message)})`);
	}
}

let validator = null; // the Promise of src/viewer/validateScene.js, imported once per process

/**
 * Validates a scene document with src/viewer/validateScene.js, the very code the viewer runs;
 * errors start with `where`. Throws RenderError(3).
 */
export async function validateSceneDocument(document, where) {
	// validateScene imports its schema as a JSON module, which plain Node does not without an
	// import attribute; Vite's module runner does. It is imported once: a batch checks many scenes.
	validator ??= import("vite").then(({ runnerImport }) =>
		runnerImport(join(REPO, "src/viewer/validateScene.js"), { configFile: false, logLevel: "error" }),
	);
	const { module } = await validator;
	try {
		module.validateScene(document, where);
	} catch (error) {
		fail(EXIT.scene, error.message);
	}
	return document;
}

/** Reads, parses and validates a scene file (src/viewer/validateScene.js); throws RenderError(3). */
export async function readScene(path) {
	return validateSceneDocument(await readJsonFile(path), path);
}
