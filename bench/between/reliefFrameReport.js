import { SCREEN_SETTINGS, TIMED_SETTINGS } from "./reliefSettings.js";

// The committed report of `npm run bench:relief-frame` (bench/results/between/frame.md, issue
// 14): the frame cost of the parallax march and the horizon shadowing against 0 steps, side by
// side, and the grazing screenshots with the measured differences between them.

const f0 = (x) => x.toFixed(0);
const f1 = (x) => x.toFixed(1);
const f2 = (x) => x.toFixed(2);
const pct = (x) => `${(100 * x).toFixed(0)} %`;

function frameTable(doc, mode) {
	const head = doc.views.map((v) => `${v.name} (${v.thetaDeg}°) ms | × 0 steps (rounds' range)`);
	const rows = [`| setting | ${head.join(" | ")} |`, `|---|${doc.views.map(() => "---|---|").join("")}`];
	for (const setting of TIMED_SETTINGS) {
		const entry = doc.frames[setting.key];
		const cells = doc.views.map((v) => {
			const e = entry[`${v.name}/${mode}`];
			return `${f0(e.ms)} | ${f2(e.ratio)} (${f2(e.ratioMin)}–${f2(e.ratioMax)})`;
		});
		rows.push(`| ${setting.label} | ${cells.join(" | ")} |`);
	}
	return rows.join("\n");
}

function relativeDescription(a, b) {
	const label = (key) => SCREEN_SETTINGS.find((s) => s.key === key)?.label ?? key;
	return `${label(a)} against ${label(b)}`;
}

function screens(doc) {
	const lines = [];
	const o = doc.options;
	for (const view of doc.views) {
		lines.push(
			`### ${view.name}: ${view.thetaDeg}° from the normal`,
			"",
			`| ${SCREEN_SETTINGS.map((s) => s.label).join(" | ")} |`,
			`|${SCREEN_SETTINGS.map(() => "---|").join("")}`,
			`| ${SCREEN_SETTINGS.map((s) => {
				const shot = doc.screenshots.find((x) => x.view === view.name && x.setting === s.key);
				return shot ? `![${view.name}, ${s.label}](${shot.file})` : "—";
			}).join(" | ")} |`,
			"",
		);
		const diffs = (doc.screenDifferences ?? []).filter((d) => d.view === view.name);
		if (diffs.length) {
			lines.push(
				"| pictures compared | mean absolute difference (8-bit steps) | sample pixels changed by > 8 steps |",
				"|---|---|---|",
			);
			for (const d of diffs)
				lines.push(`| ${relativeDescription(d.a, d.b)} | ${f1(d.mean)} | ${pct(d.changed)} |`);
			lines.push("");
		}
	}
	lines.unshift(
		`Each picture is the converged mean of ${o.samples} samples a pixel (stochastic filter, level 0: the ` +
			`material has one level), ${o.width} × ${o.height}, of the relief material on a flat sample ` +
			`(bench/between/planeGlb.js) at ${doc.views[0].pxPerTexel} screen pixels a texel at the centre, ` +
			`one light ${doc.lightThetaDeg}° from the normal, 90° in azimuth from the view. ` +
			"0 steps is the viewer's path before issue 14 (the rectified tables read at the pixel's own uv, " +
			"no march, no shadowing); 8 steps is the fit's default; 32 steps is close to converged. The " +
			"differences are over the sample's pixels (not the background), of the displayed values.",
		"",
	);
	return lines.join("\n");
}

function reliefText(r) {
	if (!r) return "**no relief** (not a relief material: the knobs change nothing)";
	return (
		`relief: height up to ${f2(r.heightMax)} texel widths, ${r.steps ?? 8} steps recommended, ` +
		`${r.refinements ?? 4} refinements, shadowing ${r.shadowing}, softness ${r.softness} rad`
	);
}

/** Markdown of a run's document (see benchReliefFrame.mjs for its fields). */
export function reliefFrameReport(doc) {
	const o = doc.options;
	const relief = doc.materials.relief;
	const flat = doc.materials.flat;
	const lines = [
		"# Relief between the measured directions: grazing views and frame cost (issue 14)",
		"",
		`Made by \`npm run bench:relief-frame -- --size ${o.width}x${o.height} --samples ${o.samples} ` +
			`--frames ${o.frames} --rounds ${o.rounds}\` on ${doc.renderer}, ${doc.machine.cpus} CPU cores ` +
			`(1-minute load average ${f1(doc.machine.loadAverage1Min)} at the start: other jobs were running); ` +
			`${doc.date}; ${doc.wallSeconds} s in all.`,
		"",
		"**These are SwiftShader figures: WebGL2 rendered on the CPU. No GPU was lent to this task**, so " +
			"the milliseconds say nothing about a GPU's; the ratios say what the march and the horizon term add " +
			"to the same shader on this renderer, where texture fetches and loops cost what they cost on a CPU.",
		"",
		`The material: the benchmark's independently made basket weave (bench/between/basket_weave.py) at ` +
			`${relief.texels.width}², fitted with \`spmm fit --parallax on --shadowing on --clusters 8 --lpca 2 ` +
			"--levels 1` (reduced options, for speed) and packed at the full tier by " +
			`bench/between/makeReliefMaterial.py: ${relief.model.maxLobes} lobes at most, residual ` +
			`${relief.model.residual} with ${relief.model.lpcaComponents} LPCA components; ${reliefText(relief.relief)}. ` +
			`For reference, a material without relief: ` +
			`${flat.name} (${flat.texels.width}², ${flat.model.maxLobes} lobes, residual ${flat.model.residual} ` +
			`with ${flat.model.lpcaComponents} components), on the same sample and views.`,
		"",
	];
	if (doc.frames) {
		const ppt = doc.views[0].pxPerTexel * (o.timeHeight / o.height);
		lines.push(
			"## Frame cost",
			"",
			`Frames of ${o.timeWidth} × ${o.timeHeight} (the screenshots' framing, ${f1(ppt)} pixels a texel at ` +
				`the centre): the median frame time of ${o.frames} frames (after two warm-up frames, which ` +
				`compile a changed shader) per setting, view and round, ${o.rounds} rounds with the settings ` +
				"interleaved. The table gives the median over rounds; each ratio is to 0 steps (the same material, " +
				"the march compiled out) in the same round and view, with the smallest and largest round's ratio. " +
				"The sample covers the lower part of the grazing frame and all of the oblique one.",
			"",
			"**The viewer's frame** (one sample into the float accumulation, then the display pass: what a " +
				"frame of `Viewer.render` costs):",
			"",
			frameTable(doc, "sample"),
			"",
		);
		if (o.modes.includes("direct"))
			lines.push(
				"**The material's pass alone** (the scene drawn straight to the canvas):",
				"",
				frameTable(doc, "direct"),
				"",
			);
		for (const view of doc.views) {
			const d = doc.frames.steps8[`${view.name}/sample`];
			const ds = doc.frames["steps8-shadowing"][`${view.name}/sample`];
			lines.push(
				`- Issue 14's aim, a frame ≤ 1.3× at the default step count (8), ${view.name} view: ` +
					`${f2(d.ratio)}× without shadowing, ${f2(ds.ratio)}× with it ` +
					`(${d.ratio <= 1.3 && ds.ratio <= 1.3 ? "met" : "not met"} on SwiftShader).`,
			);
		}
		lines.push("");
	}
	if (doc.screenshots) lines.push("## Screenshots", "", screens(doc));
	return `${lines.join("\n").trimEnd()}\n`;
}
