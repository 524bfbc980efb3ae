// The Markdown report of `npm run bench:environment` (bench/environment/benchEnvironment.mjs)
// from its environment.json document: the accuracy and cost tables and the issue's aims.

const db = (x) => (Number.isFinite(x) ? `${x.toFixed(1)} dB` : "exact");
const ms = (x) => `${x.toFixed(1)} ms`;
const ratio = (x, base) => `${(x / base).toFixed(2)}×`;

/** The aims of issue 15 that this benchmark measures, with the figures. */
export function environmentAims(doc) {
	const aims = [];
	for (const s of doc.scenes) {
		const n16 = s.medianCut[16];
		aims.push({ text: `${s.scene}: 16 median-cut lights ≥ 30 dB (${db(n16)})`, pass: n16 >= 30 });
		const acc = s.accumulated[256];
		if (acc !== undefined)
			aims.push({ text: `${s.scene}: 256 accumulated frames ≥ 40 dB (${db(acc)})`, pass: acc >= 40 });
	}
	if (doc.preprocess) {
		const p = doc.preprocess;
		aims.push({
			text: `preprocessing a ${p.width} × ${p.height} map under 200 ms (${ms(p.totalMs)})`,
			pass: p.totalMs < 200,
		});
	}
	return aims;
}

export function environmentReport(doc) {
	const lines = [
		"# Under real light: SPMMs in an environment (issue 15)",
		"",
		`Measured ${doc.date} on ${doc.renderer} (${doc.machine.cpus} CPU cores) by \`npm run bench:environment\`${doc.options.quick ? " --quick" : ""}: ${doc.options.width} × ${doc.options.height} pixels, the studio environment the viewer ships.`,
		"",
		"Accuracy runs isolate the environment's sampling: no camera jitter, the nearest texel filter, no key light or contact shadow, the standard-material parts hidden. Images are compared as displayed (Neutral tone mapping, sRGB, peak 1) over the SPMM's pixels. The reference is the mean of two independent accumulations of 64 importance-sampled lights a frame (stratified over 64 median-cut regions); its own error is estimated from the two halves' PSNR against each other (+6.0 dB for the mean of both).",
		"",
	];
	for (const s of doc.scenes) {
		const r = s.reference;
		lines.push(
			`## ${s.scene}`,
			"",
			`Reference: ${r.samplesPerPixel} importance samples a pixel over ${r.covered} pixels; halves agree to ${db(r.halvesPsnr)}, so the reference is within about ${db(r.referencePsnr)}.`,
			"",
			"| lighting | PSNR against the reference | frame time | vs one directional light |",
			"|---|---|---|---|",
			`| one directional light (the baseline; not the environment) | — | ${ms(s.frameMs.oneLight)} | 1.00× |`,
		);
		for (const n of Object.keys(s.medianCut)) {
			lines.push(
				`| median cut, ${n} lights (interactive) | ${db(s.medianCut[n])} | ${ms(s.frameMs[`env${n}`])} | ${ratio(s.frameMs[`env${n}`], s.frameMs.oneLight)} |`,
			);
		}
		for (const n of Object.keys(s.accumulated)) {
			lines.push(`| accumulated, ${n} frames of 16 lights | ${db(s.accumulated[n])} | — | — |`);
		}
		lines.push(
			"",
			"| cost | frame time | vs one directional light |",
			"|---|---|---|",
			`| key light with its shadow map (2048², PCF) | ${ms(s.frameMs.keyShadowMap)} | ${ratio(s.frameMs.keyShadowMap, s.frameMs.oneLight)} |`,
			...[1, 2, 4]
				.filter((k) => s.frameMs[`env16shadows${k}`] !== undefined)
				.map(
					(k) =>
						`| 16 median-cut lights, the strongest ${k} with a shadow map (1024²) | ${ms(s.frameMs[`env16shadows${k}`])} | ${ratio(s.frameMs[`env16shadows${k}`], s.frameMs.oneLight)} (16 lights without: ${ratio(s.frameMs.env16, s.frameMs.oneLight)}) |`,
				),
			`| key light and the contact shadow | ${ms(s.frameMs.contactShadow)} | ${ratio(s.frameMs.contactShadow, s.frameMs.oneLight)} |`,
			`| the demo's lighting: 16 environment lights, key light with shadow map, contact shadow | ${ms(s.frameMs.demoLighting)} | ${ratio(s.frameMs.demoLighting, s.frameMs.oneLight)} |`,
			"",
			`The contact shadow's update (when a model changes, not a frame): ${ms(s.contactShadowUpdateMs)}.`,
			"",
		);
	}
	if (doc.preprocess) {
		const p = doc.preprocess;
		lines.push(
			"## Preprocessing at load",
			"",
			`The studio environment, ${p.width} × ${p.height}, 16 lights (medians of the runs):`,
			"",
			"| step | time |",
			"|---|---|",
			`| parse (.hdr) | ${ms(p.parseMs)} |`,
			`| PMREM (three, for standard materials) | ${ms(p.pmremMs)} |`,
			`| median cut | ${ms(p.medianCutMs)} |`,
			`| sampling tables | ${ms(p.samplerMs)} |`,
			`| total | ${ms(p.totalMs)} |`,
			"",
		);
	}
	lines.push("## Aims", "");
	for (const aim of environmentAims(doc)) lines.push(`- ${aim.pass ? "met" : "**not met**"}: ${aim.text}`);
	lines.push("");
	return `${lines.join("\n")}`;
}
