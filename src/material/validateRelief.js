/** The march steps and refinements of a relief that does not give them (docs/format.md, "Relief"). */
export const DEFAULT_RELIEF_STEPS = 8;
export const DEFAULT_RELIEF_REFINEMENTS = 4;

/**
 * What the manifest schema cannot say about the relief of issue 14 (manifest field `relief`,
 * textures `height` and `horizon`; docs/format.md, "Relief"): field relief is present exactly
 * when texture height is, relief.shadowing is true exactly when texture horizon is present, and
 * both textures are level 0 of the material, texels.width × texels.height (not the pyramid's
 * atlas): height r16f without layers, horizon rgba16f with 2 layers (sectors 0–3, 4–7).
 * relief.method "reprojection" has neither shadowing nor the horizon texture. A manifest without
 * either texture has no relief: nothing to check. Throws an Error naming `where` (when given) and
 * the field.
 *
 * @param {object} manifest - a manifest that passed the schema
 * @param {string} [where]
 */
export function validateRelief(manifest, where = "manifest") {
	const fail = (field, message) => {
		throw new Error(`${where ? `${where}: ` : ""}field ${field}: ${message}`);
	};
	const { relief, textures, texels } = manifest;
	if (relief && !textures.height) fail("textures/height", "missing; field relief needs the height texture");
	if (!relief && textures.height) fail("relief", "missing; texture height comes with field relief");
	if (!relief && textures.horizon) fail("relief", "missing; texture horizon comes with field relief");
	if (!relief) return manifest;
	// Reprojection (docs/format.md, "Relief") fits the BTF as measured, shadows and all: a
	// horizon map would divide out what the fit never divided.
	if (relief.method === "reprojection" && relief.shadowing)
		fail("relief/shadowing", "true, but relief.method reprojection has no shadowing (needs false)");
	if (relief.method === "reprojection" && textures.horizon)
		fail("textures/horizon", "present, but relief.method reprojection has no horizon texture");
	if (relief.shadowing && !textures.horizon)
		fail("textures/horizon", "missing; relief.shadowing is true, which needs the horizon texture");
	if (!relief.shadowing && textures.horizon)
		fail("relief/shadowing", "false, but texture horizon is present (true exactly when it is)");
	const expected = { height: ["r16f", 0], horizon: ["rgba16f", 2] };
	for (const [role, [format, layers]] of Object.entries(expected)) {
		const t = textures[role];
		if (!t) continue;
		if (t.format !== format) fail(`textures/${role}/format`, `${t.format}, expected ${format}`);
		if (t.width !== texels.width || t.height !== texels.height)
			fail(
				`textures/${role}`,
				`${t.width}×${t.height}, expected level 0's ${texels.width}×${texels.height} (field texels)`,
			);
		if (t.layers !== layers) fail(`textures/${role}/layers`, `${t.layers}, expected ${layers}`);
	}
	return manifest;
}
