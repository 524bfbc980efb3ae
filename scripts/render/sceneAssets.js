import { statSync } from "node:fs";
import { dirname } from "node:path";
import { confinePath } from "./confinePath.js";
import { EXIT, fail } from "./exitCodes.js";

/**
 * The files a scene loads, checked before the browser starts: every model's URL and those of the
 * materials an assignment uses (the viewer loads no other), and the environment's (issue 15; without
 * one the viewer's own studio environment, served with the app), must be a path relative to the scene
 * file that stays inside `root` (scripts/render/confinePath.js) and names a file. Absolute URLs
 * and paths starting with / are refused, and so is any path outside the root, with
 * RenderError(3) naming the field; a file that is not there is RenderError(4). data: URLs make no
 * request and pass.
 * @param {object} document - a valid scene
 * @param {string} scenePath - the scene file, absolute
 * @param {string} root - the folder served, absolute; it holds the scene file
 * @returns {{field: string, url: string, path: string}[]}
 */
export function sceneAssets(document, scenePath, root) {
	const used = new Set(document.assignments.map((a) => a.material));
	const assets = [];
	const environment = document.environment?.url ? [document.environment] : [];
	for (const kind of ["models", "materials", "environment"]) {
		(kind === "environment" ? environment : document[kind]).forEach((entry, i) => {
			const field = kind === "environment" ? "environment/url" : `${kind}/${i}/url`;
			const url = entry.url;
			const at = `${scenePath}: field ${field}: ${url}`;
			if (/^data:/i.test(url)) return;
			if (/^[a-z][a-z0-9+.-]*:/i.test(url) || url.startsWith("//")) {
				fail(
					EXIT.scene,
					`${at} is an absolute URL; the renderer makes no network requests, so the scene's URLs must be paths relative to its file`,
				);
			}
			if (url.startsWith("/") || url.startsWith("\\")) {
				fail(EXIT.scene, `${at} starts with a slash; write it relative to the scene file's folder`);
			}
			if (kind === "materials" && !used.has(entry.id)) return;
			const target = confinePath(root, dirname(scenePath), url);
			if (target.refused) {
				const hint = target.refused.startsWith("is outside") ? "; --root names a wider folder to serve" : "";
				fail(EXIT.scene, `${at} ${target.refused}${hint}`);
			}
			if (target.missing || !statSync(target.path).isFile()) {
				fail(EXIT.asset, `${at} not found (${target.path})`);
			}
			assets.push({ field, url, path: target.path });
		});
	}
	return assets;
}
