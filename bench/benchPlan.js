import { QUALITY_PRESETS, spmmDefines } from "../src/material/spmmDefines.js";

// What a run measures: one row per configuration, for the four scalability studies of
// Silva et al. 2012 (section 4: coverage, SPMMs, triangles, lights), the baselines and the
// speed/accuracy trade, and the scenes the rows share. Pure: tested under Node
// (tests/unit/benchPlan.test.js).

/** The five demo SPMMs (public/ is served at the root), the main material's first. */
export const DEMO_MATERIALS = ["corduroy", "demo-weave", "wool-knit", "leather", "denim"].map(
	(name) => `/materials/${name}/manifest.json`,
);

/** The id of the reference row: full quality, one light; every other frame is timed against it. */
export const REFERENCE_ROW = "full-1";

/** Light counts of the lights study: every count from 1 to 8 (issue 18's aim holds at each). */
export const lightCounts = (quick) => (quick ? [1, 2] : [1, 2, 3, 4, 5, 6, 7, 8]);

/** Light counts of the unoptimised-shader rows. */
export const unoptimisedLights = (quick) => (quick ? [2] : [1, 4]);

/** Sphere scale for a target coverage (at scale 1 the sphere touches the frame: π/4 of it). */
export const scaleFor = (c) => (c >= 0.999 ? 1.5 : Math.sqrt(c / (Math.PI / 4)));

/** The knobs SPMMMaterial compiles for a config's knobs (a preset, then its overrides). */
export function effectiveKnobs(manifest, { quality = "full", ...knobs }) {
	const { maxLobes, residual, lpcaComponents } = spmmDefines(manifest, {
		...QUALITY_PRESETS[quality],
		...knobs,
	}).knobs;
	return { maxLobes, residual, lpcaComponents };
}

/**
 * The rows of a run, each {id, study, name, x, config}: config is what bench/frame.js builds
 * (mode, materials, knobs, lights, scale, segments, bands, lookup), x the study's abscissa.
 * @param {{url: string, btfUrl: string, manifest: object}} trade - the trade study's material
 * @param {{quick: boolean, main: string, mainManifest?: object}} options - main: the main
 *   material's URL; mainManifest its manifest (the stage rows turn its families off one by one)
 */
export function plan(trade, { quick, main, mainManifest }) {
	const rows = [];
	const add = (id, study, name, config, x) => rows.push({ id, study, name, x, config });
	const spmm = (knobs = { quality: "full" }, extra = {}) => ({
		mode: "spmm",
		materials: [main],
		knobs,
		lights: 1,
		...extra,
	});
	const pick = (full, few) => (quick ? few : full);

	// The presets and the reference frames of the main material, one light.
	add(REFERENCE_ROW, "presets", "SPMM full", spmm());
	for (const q of ["balanced", "fast", "lobes"]) add(`${q}-1`, "presets", `SPMM ${q}`, spmm({ quality: q }));
	add(
		"base-1",
		"presets",
		"SPMM base (no lobe families, no residual)",
		spmm({ residual: "none", families: [] }),
	);
	add("physical-1", "baselines", "MeshPhysicalMaterial", { mode: "physical", materials: [], lights: 1 });
	// What a web developer would put on a product page instead (issue 18): the full texture set
	// at the main material's texel density.
	const texels = mainManifest?.texels?.width ?? 32;
	add("physical-textured-1", "baselines", "MeshPhysicalMaterial, textured", {
		mode: "physical-textured",
		materials: [],
		textureSize: texels,
		lights: 1,
	});
	add("btf-1", "baselines", "raw BTF (nine samples)", {
		mode: "btf",
		materials: [trade.url],
		btf: trade.btfUrl,
		lights: 1,
	});

	// Study 1 (Silva et al. 2012, Fig. 4a): coverage of the target.
	for (const c of pick([0.1, 0.25, 0.5, 0.78, 1], [0.25, 1]))
		add(
			`coverage-${c}`,
			"coverage",
			`coverage ${Math.round(100 * c)} %`,
			c === 0.78 ? spmm() : spmm(undefined, { scale: scaleFor(c) }),
			c,
		);
	// Study 2 (Fig. 4b): different SPMMs at the same coverage.
	for (const n of pick([1, 2, 3, 4, 5], [1, 2]))
		add(
			`materials-${n}`,
			"materials",
			`${n} SPMM${n > 1 ? "s" : ""}`,
			n > 1 ? spmm(undefined, { materials: DEMO_MATERIALS.slice(0, n), bands: n }) : spmm(),
			n,
		);
	// Study 3 (Fig. 5a): triangles.
	for (const [w, h] of pick(
		[
			[8, 6],
			[32, 24],
			[128, 96],
			[256, 192],
			[512, 384],
		],
		[
			[16, 12],
			[128, 96],
		],
	))
		add(
			`triangles-${w}x${h}`,
			"triangles",
			`sphere ${w}×${h}`,
			w === 128 ? spmm() : spmm(undefined, { segments: [w, h] }),
			2 * w * (h - 1),
		);
	// Study 4 (Fig. 5b): directional lights; MeshPhysicalMaterial beside it.
	for (const n of lightCounts(quick))
		add(
			`lights-${n}`,
			"lights",
			`SPMM full, ${n} lights`,
			n > 1 ? spmm(undefined, { lights: n }) : spmm(),
			n,
		);
	for (const n of pick([1, 2, 4, 8], [1, 2])) {
		add(
			`lights-physical-${n}`,
			"lights-physical",
			`MeshPhysicalMaterial, ${n} lights`,
			{ mode: "physical", materials: [], lights: n },
			n,
		);
	}
	// The unoptimised shader of Silva et al. 2012 and each optimisation turned off alone
	// (the SPMM_UNOPTIMISED flags of shaders/evaluate_spmm.glsl).
	for (const lights of unoptimisedLights(quick))
		for (const [flags, what] of [
			[7, "unoptimised (all three)"],
			[1, "without the per-texel lobe count"],
			[2, "without the grid/map (linear search)"],
			[4, "without once-a-fragment work"],
			[8, "without the hull's inside circle (every edge visited)"],
		])
			add(
				`unopt-${flags}-${lights}`,
				"unoptimised",
				`${what}, ${lights} light${lights > 1 ? "s" : ""}`,
				spmm({ quality: "full", unoptimised: flags }, { lights }),
				flags,
			);

	// The cost breakdown by stage (issue 18): each row removes one stage from the reference frame
	// (the lobes preset removes the residual, base-1 the lobes too); the time it saves is the
	// stage's cost. The triangle lookups are replaced by fixed weights (SPMM_BENCH_SKIP), the
	// families turned off one at a time, the LPCA terms counted down.
	const stage = (id, name, knobs, extra) => add(`stage-${id}`, "stages", name, spmm(knobs, extra));
	stage("no-tonemap", "without tone mapping", { quality: "full" }, { toneMapped: false });
	stage(
		"no-light-lookup",
		"without the light's triangle lookup",
		{ quality: "full" },
		{ defines: { SPMM_BENCH_SKIP: 1 } },
	);
	stage(
		"no-view-lookup",
		"without the view's triangle lookup",
		{ quality: "full" },
		{ defines: { SPMM_BENCH_SKIP: 2 } },
	);
	const main0 = mainManifest?.model;
	for (let k = 0; k < (main0?.lpcaComponents ?? 0); k++)
		stage(`lpca-${k}`, `LPCA ${k} of ${main0.lpcaComponents} terms`, { quality: "full", lpcaComponents: k });
	const families = main0?.families ?? [];
	if (families.length > 1)
		for (const family of quick ? families.slice(0, 1) : families)
			stage(`without-${family}`, `without the ${family} lobes`, {
				quality: "full",
				families: families.filter((f) => f !== family),
			});
	for (const lights of quick ? [1] : [1, 4])
		stage(
			`hoisted-${lights}`,
			`lobes hoisted out of the light loop (Silva et al. 2012), ${lights} light${lights > 1 ? "s" : ""}`,
			{ quality: "full" },
			{ lights, defines: { SPMM_HOIST_LOBES: 1 } },
		);

	// The depth pre-pass (issue 18) on the demo's shoe, one SPMM a slot, from the front and from
	// behind into its opening (where the lining shows): without and with it.
	for (const [view, direction] of [
		["front", [0.6, 0.45, 0.66]],
		["heel", [-0.35, 0.75, -0.55]],
	])
		for (const on of [false, true])
			add(
				`shoe-${view}-${on ? "prepass" : "plain"}`,
				"prepass",
				`shoe from the ${view}${on ? ", depth pre-pass" : ""}`,
				{
					mode: "spmm",
					model: "/models/shoe.glb",
					view: direction,
					materials: DEMO_MATERIALS,
					knobs: { quality: "full" },
					lights: 1,
					...(on ? { prepass: true } : {}),
				},
			);

	// The speed/accuracy trade on the material with a raw BTF: presets, then one knob at a time.
	const t = (id, name, knobs, lookup) =>
		add(`trade-${id}`, "trade", name, { mode: "spmm", materials: [trade.url], knobs, lookup, lights: 1 });
	const m = trade.manifest.model;
	t("full", "full", { quality: "full" });
	for (const q of ["balanced", "fast", "lobes"]) t(q, q, { quality: q });
	for (let k = 0; k < m.lpcaComponents; k++)
		if (!quick || k === 0)
			t(`lpca-${k}`, `LPCA ${k} of ${m.lpcaComponents}`, { quality: "full", lpcaComponents: k });
	for (let n = 1; n < m.maxLobes; n++)
		if (!quick || n === 1) t(`lobes-${n}`, `≤ ${n} lobes`, { quality: "full", maxLobes: n });
	t("residual-none", "residual none", { quality: "full", residual: "none" });
	t("residual-mean", "residual mean", { quality: "full", residual: "mean" });
	t("lookup-linear", "lookup linear", { quality: "full" }, 0);
	t("lookup-grid", "lookup grid", { quality: "full" }, 1);
	return rows;
}

/**
 * The scenes to build and time, each {id, config, rows}: rows with the same configuration (the
 * reference frame recurs in most studies) share one, and so do trade rows that compile the same
 * shader (the lobes preset and residual none, say). Scenes keep the order of their first row.
 * @param {object[]} rows - plan()'s rows
 * @param {object} tradeManifest - the trade material's manifest, for the shader its knobs compile
 */
export function shareScenes(rows, tradeManifest) {
	const scenes = new Map();
	for (const row of rows) {
		const key =
			row.study === "trade"
				? JSON.stringify({
						knobs: effectiveKnobs(tradeManifest, row.config.knobs),
						lookup: row.config.lookup ?? 2,
					})
				: JSON.stringify(row.config);
		if (!scenes.has(key)) scenes.set(key, { id: `scene-${scenes.size}`, config: row.config, rows: [] });
		scenes.get(key).rows.push(row);
	}
	return [...scenes.values()];
}
