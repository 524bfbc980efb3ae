import { realpathSync } from "node:fs";
import { dirname } from "node:path";
import { applyLighting } from "./applyLighting.js";
import { isInside } from "./confinePath.js";
import { EXIT, fail } from "./exitCodes.js";
import { readJsonFile, validateSceneDocument } from "./readScene.js";
import { DEFAULT_SIZE, SAMPLING } from "./renderArgs.js";
import { sceneAssets } from "./sceneAssets.js";

// One render's scene, ready for the page (scripts/render/renderPage.js): the scene file read and
// validated, the job's changes applied (docs/render.md: a camera, assignments, the preset, knobs,
// lighting) and validated again, its folder inside the root and every file it loads checked
// (sceneAssets). Runs before the browser starts; throws RenderError with the exit code.

/**
 * The scene file's document, read and validated once per file (a batch names one scene many
 * times); every job gets its own copy. `cache`: a Map of path → Promise.
 */
function sceneDocument(path, cache) {
	if (!cache.has(path)) {
		const read = readJsonFile(path).then((document) => validateSceneDocument(document, path));
		read.catch(() => {});
		cache.set(path, read);
	}
	return cache.get(path).then((document) => structuredClone(document));
}

/**
 * `assignments` of a job in place of the scene's for the same model and slot (or added).
 * Alternatives of a replaced slot go: a render shows the material named.
 */
function assign(document, assignments) {
	const next = [...document.assignments];
	for (const a of assignments) {
		const i = next.findIndex((b) => b.model === a.model && b.slot === a.slot);
		if (i < 0) next.push({ ...a });
		else next[i] = { ...a };
	}
	document.assignments = next;
}

/**
 * @param {object} job - scripts/render/jobsFile.js's (or the command line's): scene (absolute),
 *   where (for messages of the job's own fields; the scene's path when none), width?, height?,
 *   samples?, quality?, knobs?, camera?, assignments?, lighting?, format?
 * @param {{root: string, cache?: Map}} options - root: the folder served (a real path)
 * @returns {Promise<{scenePath, sceneFolder, document, assets, width, height, samples}>}
 */
export async function prepareJob(job, { root, cache = new Map() }) {
	const scenePath = job.scene;
	const document = await sceneDocument(scenePath, cache);
	const sceneFolder = realpathSync(dirname(scenePath));
	if (!isInside(root, sceneFolder)) {
		fail(EXIT.scene, `${job.where ?? scenePath}: field scene: ${scenePath} is outside the root ${root}`);
	}
	applyLighting(document, job.lighting ?? {});
	const changed = ["camera", "assignments", "knobs"].filter((name) => job[name] !== undefined);
	if (job.camera) document.camera = job.camera;
	if (job.assignments) assign(document, job.assignments);
	if (job.knobs) document.knobs = { ...document.knobs, ...job.knobs };
	if (changed.length || (job.where && Object.keys(job.lighting ?? {}).length)) {
		// The job's changes are checked as part of the scene: a bad camera or an unknown material
		// id is this job's failure (exit 3), named with the job and the scene's field.
		await validateSceneDocument(document, job.where ? `${job.where} (${scenePath})` : scenePath);
	}
	if (job.quality) document.quality = job.quality;
	if (job.format === "jpeg" && document.background === "transparent") {
		fail(
			EXIT.scene,
			`${job.where ?? scenePath}: field background: transparent, but jpeg has no alpha channel; use png, png16 or webp`,
		);
	}
	const assets = sceneAssets(document, scenePath, root);
	return {
		scenePath,
		sceneFolder,
		document,
		assets,
		width: job.width ?? document.canvas?.width ?? DEFAULT_SIZE.width,
		height: job.height ?? document.canvas?.height ?? DEFAULT_SIZE.height,
		samples: job.samples ?? document.samples ?? SAMPLING.defaultSamples,
	};
}
