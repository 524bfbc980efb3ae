/**
 * The first tier of a streamed material (issue 16: on slow 4G the demo took 31 s to show its
 * product, 5.8 MB of which 5.7 MB are the five residual textures). A material streams in two
 * steps: first what the quality preset `lobes` reads (the texels, lobes and lobe table, the
 * direction tables, and the relief's textures: every lobe and the parallax, no residual), shown at
 * once; then the residual and the LPCA coefficients, and the material upgrades in place to what
 * the scene asked for.
 *
 * The first tier is described by a manifest of its own: the packed manifest as if packed without
 * a residual (model.residual "none", no LPCA components, in every pyramid level too), so that the
 * loader's checks and the shader's knobs (clamped to what a manifest packs) need no case of their
 * own. Pure: no fetch, no WebGL.
 */

/** The texture roles the first tier leaves for later (docs/format.md: the residual's two files). */
export const DEFERRED_ROLES = Object.freeze(["residual", "lpca"]);

/**
 * The first tier of a validated manifest: {manifest, deferred}, where `deferred` is the set of
 * file paths that come later; or null when nothing would be deferred (a material packed without a
 * residual is its own first tier).
 *
 * @param {object} manifest - a manifest that passed validateManifest
 * @returns {{manifest: object, deferred: Set<string>} | null}
 */
export function firstTier(manifest) {
	const deferred = new Set(
		DEFERRED_ROLES.map((role) => manifest.textures[role]?.file).filter((file) => file !== undefined),
	);
	if (deferred.size === 0) return null;
	// A file another role still reads stays (never so in a packed material; cheap to be sure).
	for (const [role, texture] of Object.entries(manifest.textures))
		if (!DEFERRED_ROLES.includes(role)) deferred.delete(texture.file);
	for (const role of ["light", "view"]) deferred.delete(manifest.directions[role]);
	const textures = Object.fromEntries(
		Object.entries(manifest.textures).filter(([role]) => !DEFERRED_ROLES.includes(role)),
	);
	return {
		manifest: {
			...manifest,
			model: { ...manifest.model, residual: "none", lpcaComponents: 0 },
			textures,
			files: manifest.files.filter((f) => !deferred.has(f.path)),
			...(manifest.levels
				? { levels: manifest.levels.map((level) => ({ ...level, lpcaComponents: 0, residualLayer: 0 })) }
				: {}),
		},
		deferred,
	};
}
