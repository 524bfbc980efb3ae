/**
 * The levels of a material's prefiltered pyramid (issue 13; docs/format.md, manifest field
 * `levels`): level k is the BTF box-filtered 2^k × 2^k in space, fitted on its own, its texels at
 * (x, y) of the texels / lobes / lpca atlases. A manifest without `levels` is one level: level 0,
 * the whole texture, the model's clusters, lobes and LPCA components, residual layer 0.
 *
 * @param {object} manifest - a manifest that passed the schema
 * @returns {{level: number, x: number, y: number, width: number, height: number, clusters: number,
 *   maxLobes: number, lpcaComponents: number, residualLayer: number}[]}
 */
export function materialLevels(manifest) {
	if (manifest.levels) return manifest.levels;
	const { width, height } = manifest.texels;
	const { maxLobes, lpcaComponents } = manifest.model;
	return [
		{
			level: 0,
			x: 0,
			y: 0,
			width,
			height,
			clusters: manifest.clusters,
			maxLobes,
			lpcaComponents,
			residualLayer: 0,
		},
	];
}

/**
 * What the manifest schema cannot say about `levels` (none: nothing to check): level k is the k-th entry, level 0 is the
 * model itself (texels' size at (0, 0), the model's clusters, lobes and LPCA components), level k
 * has (width >> k) × (height >> k) texels and at most level 0's lobes and components, every
 * rectangle lies inside the atlases (textures texels, lobes, lpca) and every level's residual
 * layers inside the residual texture. Throws an Error naming `where` (when given) and the field.
 *
 * @param {object} manifest - a manifest that passed the schema
 * @param {string} [where]
 */
export function validateLevels(manifest, where = "manifest") {
	const levels = manifest.levels;
	const fail = (field, message) => {
		throw new Error(`${where ? `${where}: ` : ""}field ${field}: ${message}`);
	};
	if (!levels) return manifest; // one level: checkMaterial checks the textures' size
	const atlas = manifest.textures.texels;
	const { width, height } = manifest.texels;
	const model = manifest.model;
	for (const role of ["lobes", "lpca"]) {
		const t = manifest.textures[role];
		if (t && (t.width !== atlas.width || t.height !== atlas.height))
			fail(`textures/${role}`, `${t.width}×${t.height}, the texels atlas is ${atlas.width}×${atlas.height}`);
	}
	const residual = manifest.textures.residual;
	levels.forEach((level, k) => {
		const field = `levels/${k}`;
		if (level.level !== k)
			fail(`${field}/level`, `${level.level}, expected ${k} (levels are listed in order)`);
		const w = width >> k;
		const h = height >> k;
		if (level.width !== w || level.height !== h)
			fail(
				`${field}/width`,
				`${level.width}×${level.height}, expected ${w}×${h} (texels ${width}×${height} halved ${k} times)`,
			);
		if (k === 0) {
			if (level.x !== 0 || level.y !== 0)
				fail(`${field}/x`, `(${level.x}, ${level.y}); level 0 is at (0, 0)`);
			for (const [name, want] of [
				["clusters", manifest.clusters],
				["maxLobes", model.maxLobes],
				["lpcaComponents", model.lpcaComponents],
			]) {
				if (level[name] !== want) fail(`${field}/${name}`, `${level[name]}, the model's is ${want}`);
			}
		}
		if (level.x + level.width > atlas.width || level.y + level.height > atlas.height)
			fail(
				`${field}/x`,
				`the level's ${level.width}×${level.height} texels at (${level.x}, ${level.y}) lie outside the ` +
					`${atlas.width}×${atlas.height} atlas (field textures/texels)`,
			);
		if (level.clusters > manifest.clusters)
			fail(
				`${field}/clusters`,
				`${level.clusters}, more than level 0's ${manifest.clusters} (field clusters)`,
			);
		if (level.maxLobes > model.maxLobes)
			fail(`${field}/maxLobes`, `${level.maxLobes}, more than model.maxLobes ${model.maxLobes}`);
		if (level.lpcaComponents > model.lpcaComponents)
			fail(
				`${field}/lpcaComponents`,
				`${level.lpcaComponents}, more than model.lpcaComponents ${model.lpcaComponents}`,
			);
		if (residual) {
			const end = level.residualLayer + level.clusters * (1 + level.lpcaComponents);
			if (end > residual.layers)
				fail(
					`${field}/residualLayer`,
					`the level's ${level.clusters} clusters × (1 + ${level.lpcaComponents}) layers from layer ` +
						`${level.residualLayer} end at ${end}, beyond the residual texture's ${residual.layers} layers ` +
						`(field textures/residual)`,
				);
		}
	});
	return manifest;
}

/** The residual layers the levels reach: the residual texture's layer count. */
export function residualLayers(levels) {
	return Math.max(...levels.map((l) => l.residualLayer + l.clusters * (1 + l.lpcaComponents)));
}
