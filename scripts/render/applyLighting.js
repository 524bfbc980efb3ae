/**
 * The render command's lighting overrides (issue 15; scripts/render/renderArgs.js) applied to a
 * scene document, which becomes version 2 if it was version 1 (with version 1's meaning kept:
 * no environment unless --environment gives one). --environment: "studio" (the viewer's own),
 * "none", or a path relative to the scene file, checked with the scene's other files.
 * @returns {object} the document, changed in place
 */
export function applyLighting(document, { environment, background, exposure, toneMapping, shadow } = {}) {
	const any = [environment, background, exposure, toneMapping, shadow].some((v) => v !== undefined);
	if (!any) return document;
	if (document.version === 1) {
		document.version = 2;
		if (document.environment === undefined) document.environment = null;
	}
	const kept = document.environment ? { ...document.environment } : {};
	delete kept.url;
	if (environment === "none") document.environment = null;
	else if (environment === "studio") document.environment = kept;
	else if (environment !== undefined) document.environment = { ...kept, url: environment };
	if (background !== undefined) document.background = background;
	if (exposure !== undefined) document.exposure = exposure;
	if (toneMapping !== undefined) document.toneMapping = toneMapping;
	if (shadow !== undefined) document.shadow = { ...document.shadow, intensity: shadow };
	return document;
}
