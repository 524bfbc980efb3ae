// Pure helpers of `npm run bench`: order statistics, least-squares lines, the bytes a
// knob setting reads, and the summary of a run (the four studies' slopes, the baselines' ratios,
// the speed/accuracy table and the aims). No DOM, no WebGL: tested under Node
// (tests/unit/benchAnalysis.test.js).

/** q-quantile of xs with linear interpolation between order statistics (numpy's default). */
export function quantile(xs, q) {
	if (!xs.length) return Number.NaN;
	const s = [...xs].sort((a, b) => a - b);
	const at = q * (s.length - 1);
	const lo = Math.floor(at);
	const hi = Math.min(lo + 1, s.length - 1);
	return s[lo] + (s[hi] - s[lo]) * (at - lo);
}

/** Median and the 10th/90th percentiles (the spread) of frame times. */
export function spread(xs) {
	return { medianMs: quantile(xs, 0.5), p10Ms: quantile(xs, 0.1), p90Ms: quantile(xs, 0.9), n: xs.length };
}

/** Least-squares line y = intercept + slope·x, with r². */
export function fitLine(xs, ys) {
	const n = xs.length;
	const mx = xs.reduce((a, b) => a + b, 0) / n;
	const my = ys.reduce((a, b) => a + b, 0) / n;
	let sxy = 0;
	let sxx = 0;
	let syy = 0;
	for (let i = 0; i < n; i++) {
		sxy += (xs[i] - mx) * (ys[i] - my);
		sxx += (xs[i] - mx) ** 2;
		syy += (ys[i] - my) ** 2;
	}
	const slope = sxx > 0 ? sxy / sxx : 0;
	return { slope, intercept: my - slope * mx, r2: sxx > 0 && syy > 0 ? (sxy * sxy) / (sxx * syy) : 1 };
}

const BYTES_PER_TEXEL = { rg8ui: 2, rgba16ui: 8, rgba16f: 8, rgb16f: 6 };

/**
 * Bytes of the textures that a knob setting reads, from a manifest (version 2): the texel
 * texture, `maxLobes` lobe layers, the lobe table, the residual layers of the mode (C means, and
 * C·k LPCA bases for k components), ⌈k/4⌉ coefficient layers, and the direction files; what a
 * tier packed for exactly these knobs would ship, less the KTX2 headers (about 100 bytes a file).
 *
 * @param {object} manifest
 * @param {{maxLobes: number, residual: "none"|"mean"|"lpca", lpcaComponents: number}} knobs -
 *   as SPMMMaterial.knobs reports them (clamped)
 */
export function knobBytes(manifest, knobs) {
	const t = manifest.textures;
	const size = (tex, layers = Math.max(1, tex.layers)) =>
		tex.width * tex.height * layers * BYTES_PER_TEXEL[tex.format];
	let bytes = size(t.texels) + size(t.lobes, knobs.maxLobes) + size(t.lobeTable);
	if (knobs.residual !== "none" && t.residual) {
		const k = knobs.residual === "lpca" ? knobs.lpcaComponents : 0;
		bytes += size(t.residual, manifest.clusters * (1 + k));
		if (k > 0 && t.lpca) bytes += size(t.lpca, Math.ceil(k / 4));
	}
	const files = new Set(Object.values(manifest.directions));
	for (const f of manifest.files) if (files.has(f.path)) bytes += f.bytes;
	return bytes;
}

/** The fit report level (spmm report) whose error a knob setting shows, or null. */
export function reportLevel(knobs, packedMaxLobes) {
	if (knobs.maxLobes < packedMaxLobes) return null; // the report keeps every lobe
	if (knobs.residual === "none") return "lobes";
	if (knobs.residual === "mean" || knobs.lpcaComponents === 0) return "mean";
	return `lpca${knobs.lpcaComponents}`;
}

/** Indices of the points not dominated in (time, error): nothing else is as fast and as exact. */
export function paretoFront(points) {
	return points
		.map((p, i) => ({ ...p, i }))
		.filter(
			(p) =>
				!points.some((q) => q.time <= p.time && q.error <= p.error && (q.time < p.time || q.error < p.error)),
		)
		.map((p) => p.i);
}

/**
 * The summary of a run from its rows (each {id, study, x?, timeMs, …}): the studies' lines in
 * relative units, the baselines' ratios, the trade table and the aims.
 *
 * @param {object[]} rows
 * @param {{physicalId: string, fullId: string}} ids - the reference rows
 */
export function summarise(rows, extra = {}) {
	const byId = new Map(rows.map((r) => [r.id, r]));
	const t = (id) => byId.get(id)?.timeMs ?? Number.NaN;
	const study = (name) => rows.filter((r) => r.study === name).sort((a, b) => a.x - b.x);
	const line = (name, xOf = (r) => r.x, ref = null) => {
		const points = study(name);
		if (points.length < 2) return null;
		const xs = points.map(xOf);
		const fit = fitLine(
			xs,
			points.map((r) => r.timeMs),
		);
		const refMs = ref ?? points[0].timeMs;
		return {
			...fit,
			refMs,
			relativeSlope: fit.slope / refMs,
			xs,
			relative: points.map((r) => r.timeMs / refMs),
		};
	};
	const full1 = t("full-1");
	const studies = {
		coverage: line("coverage", (r) => r.coverage, t("full-1")),
		materials: line("materials"),
		triangles: line("triangles", (r) => r.triangles, t("full-1")),
		lights: line("lights"),
		lightsPhysical: line("lights-physical"),
	};
	const marginal = (prefix, one) =>
		Object.fromEntries(
			rows.filter((r) => r.study === prefix && r.x > 1).map((r) => [r.x, (r.timeMs / one - 1) / (r.x - 1)]),
		);
	const textured = t("physical-textured-1");
	const baselines = {
		fullToPhysical: full1 / t("physical-1"),
		fullToTextured: full1 / textured,
		texturedToPhysical: textured / t("physical-1"),
		btfToFull: t("btf-1") / full1,
		extraLight: marginal("lights", full1),
		extraLightPhysical: marginal("lights-physical", t("physical-1")),
		residualToLobes: (full1 - t("lobes-1")) / (t("lobes-1") - t("base-1")),
		presetsToFull: Object.fromEntries(
			["full", "balanced", "fast", "lobes"].map((q) => [q, t(`${q}-1`) / full1]),
		),
		presetsToPhysical: Object.fromEntries(
			["full", "balanced", "fast", "lobes"].map((q) => [q, t(`${q}-1`) / t("physical-1")]),
		),
		presetsToTextured: Object.fromEntries(
			["full", "balanced", "fast", "lobes"].map((q) => [q, t(`${q}-1`) / textured]),
		),
	};
	// The cost breakdown (issue 18): what removing each stage saves, as a share of the full frame.
	const stages = rows
		.filter((r) => r.study === "stages" || r.id === "lobes-1" || r.id === "base-1")
		.map((r) => {
			const lights = r.config?.lights ?? 1;
			const timeRatio = r.timeMs / t(lights > 1 ? `lights-${lights}` : "full-1");
			const names = {
				"lobes-1": "without the residual (lobes preset)",
				"base-1": "without lobes and residual (base)",
			};
			return { id: r.id, name: names[r.id] ?? r.name, lights, timeRatio, saved: 1 - timeRatio };
		});
	// The depth pre-pass on the shoe (issue 18): each view's frame with it over the frame without it,
	// beside the overdraw it would remove (fragments shaded per covered pixel without it).
	const prepass = rows
		.filter((r) => r.study === "prepass" && r.config?.prepass)
		.map((r) => {
			const plain = rows.find(
				(p) =>
					p.study === "prepass" && !p.config?.prepass && String(p.config?.view) === String(r.config.view),
			);
			return {
				id: r.id,
				name: plain?.name ?? r.name,
				plainMs: plain?.timeMs ?? null,
				prepassMs: r.timeMs,
				timeRatio: plain ? r.timeMs / plain.timeMs : null,
				shadedPerPixel: plain?.shadedPerPixel ?? null,
				imageRmse: r.image?.rmse ?? null,
			};
		});
	const optimisations = {};
	for (const lights of extra.unoptimisedLights ?? []) {
		const opt = t(lights === 1 ? "full-1" : `lights-${lights}`);
		optimisations[lights] = {
			unoptimisedToOptimised: t(`unopt-7-${lights}`) / opt,
			lobeCount: t(`unopt-1-${lights}`) / opt,
			trianglesGrid: t(`unopt-2-${lights}`) / opt,
			onceAFragment: t(`unopt-4-${lights}`) / opt,
			hullCircle: t(`unopt-8-${lights}`) / opt,
		};
	}
	const trade = rows.filter((r) => r.study === "trade");
	const fullTrade = trade.find((r) => r.id === "trade-full");
	const tradeTable = trade.map((r) => ({
		id: r.id,
		name: r.name,
		knobs: r.knobs,
		timeRatio: r.timeMs / fullTrade.timeMs,
		toPhysical: r.timeMs / t("physical-1"),
		toTextured: r.timeMs / textured,
		bytes: r.bytes,
		imagePsnrDb: r.image?.psnrDb ?? null,
		imageRmse: r.image?.rmse ?? null,
		psnrLostDb: fullTrade.image && r.image ? fullTrade.image.psnrDb - r.image.psnrDb : null,
		heldOutPsnrDb: r.heldOutPsnrDb ?? null,
	}));
	const front = paretoFront(
		tradeTable.map((r) => ({ time: r.timeRatio, error: r.imageRmse ?? Number.POSITIVE_INFINITY })),
	);
	for (const i of front) tradeTable[i].pareto = true;
	return { studies, baselines, optimisations, stages, prepass, trade: tradeTable };
}

/**
 * The project's performance aims (issue 18), each {aim, figure, met}: full quality ≤ 2× the
 * textured MeshPhysicalMaterial (the untextured ratio beside it); a preset ≤ 1× it with ≤ 1 dB
 * image PSNR lost; each extra light ≤ 0.35× the one-light frame at every measured count; residual
 * interpolation ≤ half the lobe evaluation; a full-quality 256² material ≤ 12.4 MB.
 */
export function aims(summary, sizeAim) {
	const b = summary.baselines;
	// Presets and knobs; not the lookups, which change no value and are slower than the default map.
	const fastCandidates = summary.trade.filter(
		(r) => r.id !== "trade-full" && !r.id.startsWith("trade-lookup") && r.psnrLostDb !== null,
	);
	const fast = fastCandidates.filter((r) => r.psnrLostDb <= 1).sort((a, c) => a.toTextured - c.toTextured)[0];
	const lightSlope = summary.studies.lights?.relativeSlope ?? Number.NaN;
	const marginals = Object.entries(b.extraLight);
	const [worstCount, worstLight] = marginals.reduce((w, m) => (m[1] > w[1] ? m : w), [null, -Infinity]);
	return [
		{
			aim: "full quality ≤ 2× the textured MeshPhysicalMaterial frame",
			figure: `${b.fullToTextured.toFixed(2)}× (${b.fullToPhysical.toFixed(2)}× the untextured one)`,
			met: b.fullToTextured <= 2,
		},
		{
			aim: "a preset ≤ 1× the textured MeshPhysicalMaterial with ≤ 1 dB image PSNR lost",
			figure: fast
				? `${fast.name}: ${fast.toTextured.toFixed(2)}×, ${fast.psnrLostDb.toFixed(2)} dB lost`
				: "no setting within 1 dB",
			met: Boolean(fast && fast.toTextured <= 1),
		},
		{
			aim: "each extra light ≤ 0.35× the one-light frame, at every count measured",
			figure: `worst ${worstLight.toFixed(3)}× at ${worstCount} lights (fitted slope ${lightSlope.toFixed(3)}×)`,
			met: marginals.length > 0 && worstLight <= 0.35,
		},
		{
			aim: "residual interpolation ≤ half the lobe evaluation cost",
			figure: `${b.residualToLobes.toFixed(2)}×`,
			met: b.residualToLobes <= 0.5,
		},
		{
			aim: "a full-quality 256² material ≤ 12.4 MB",
			figure: sizeAim ? sizeAim.figure : "not measured",
			met: sizeAim ? sizeAim.bytes <= 12.4e6 : null,
		},
	];
}
