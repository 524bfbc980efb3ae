import { SCREEN_SETTINGS, TIMED_SETTINGS } from "./reliefSettings.js";

// The committed report of `npm run bench:relief-frame` (bench/results/between/frame.md, issue
// 14): the frame cost of the parallax march and the horizon shadowing against 0 steps, side by
// side, and the grazing screenshots with the measured differences between them.

const f0 = (x) => x.toFixed(0);
const f1 = (x) => x.toFixed(1);
const f2 = (x) => x.toFixed(2);
const pct = (x) => `${(100 * x).toFixed(0)} %`;
const plural = (n, one, many) => `${n} ${n === 1 ? one : many}`;
const label = (key) => [...SCREEN_SETTINGS, ...TIMED_SETTINGS].find((s) => s.key === key)?.label ?? key;

function partLine(part, name) {
	return (
		`${name}: ${part.date}, ${part.wallSeconds} s, 1-minute load average ${f1(part.loadAverage1Min)} ` +
		"at its start (other jobs shared the cores)."
	);
}

function frameTable(doc, mode) {
	const head = doc.views.map(
		(v) => `${v.name} (${v.thetaDeg}°): median ms (fastest) | × 0 steps (quartiles)`,
	);
	const rows = [`| setting | ${head.join(" | ")} |`, `|---|${doc.views.map(() => "---|---|").join("")}`];
	for (const setting of TIMED_SETTINGS) {
		const entry = doc.frames.summary[setting.key];
		const cells = doc.views.map((v) => {
			const e = entry[`${v.name}/${mode}`];
			return `${f0(e.ms)} (${f0(e.fastestMs)}) | ${f2(e.ratio)} (${f2(e.ratioLow)}–${f2(e.ratioHigh)})`;
		});
		rows.push(`| ${setting.label} | ${cells.join(" | ")} |`);
	}
	return rows.join("\n");
}

function frameSection(doc) {
	const f = doc.frames;
	const ppt = doc.screens ? doc.screens.pxPerTexel * (f.height / doc.screens.height) : undefined;
	const lines = [
		"## Frame cost",
		"",
		`Frames of ${f.width} × ${f.height}` +
			(ppt ? ` (the screenshots' framing, ${f1(ppt)} pixels a texel at the centre)` : "") +
			`, ${plural(f.passes.length, "pass", "passes")}: each pass times one frame of every setting in every view, ` +
			"one after the other (each compiled variant is a material of its own in the page, so that none " +
			"recompiles; the step count is a uniform), after two untimed frames of each. The table gives the " +
			"median frame time over the passes (and the fastest), and the median over passes of the ratio to 0 " +
			"steps (the same material, the march compiled out) in the same pass and view, with its quartiles: " +
			"the spread the load of the other jobs gives. The sample covers the lower part of the grazing " +
			`frame and all of the oblique one. ${partLine(f, "Run")}`,
		"",
		"**The viewer's frame** (one sample into the float accumulation, then the display pass: what a " +
			"frame of `Viewer.render` costs):",
		"",
		frameTable(doc, "sample"),
		"",
	];
	if (f.modes.includes("direct"))
		lines.push(
			"**The material's pass alone** (the scene drawn straight to the canvas):",
			"",
			frameTable(doc, "direct"),
			"",
		);
	for (const view of doc.views) {
		const d = f.summary.steps8[`${view.name}/sample`];
		const ds = f.summary["steps8-shadowing"][`${view.name}/sample`];
		lines.push(
			`- Issue 14's aim, a frame ≤ 1.3× at the default step count (8), ${view.name} view: ` +
				`${f2(d.ratio)}× without shadowing, ${f2(ds.ratio)}× with it ` +
				`(${d.ratio <= 1.3 && ds.ratio <= 1.3 ? "met" : "not met"} on SwiftShader).`,
		);
	}
	lines.push("");
	return lines;
}

/** What the differences of a view say, in words (each figure from the table above it). */
function summary(diffs, view) {
	const get = (a, b) => diffs.find((d) => d.a === a && d.b === b);
	const march = get("steps8", "steps0");
	const converged = get("steps32", "steps8");
	const shadow = get("steps8-shadowing", "steps8");
	if (!march || !converged || !shadow) return [];
	const verdict =
		converged.changed < 0.01 ? "the default has converged here" : "the default has not converged here";
	return [
		`At ${view.thetaDeg}°, the march at the default 8 steps moves ${pct(march.changed)} of the sample's ` +
			`pixels by more than 8 steps against 0 steps, and 32 steps changes ${pct(converged.changed)} ` +
			`against 8 (mean ${f1(converged.mean)}): ${verdict}. ` +
			`Shadowing changes ${pct(shadow.changed)} of them (mean ${f1(shadow.mean)}).`,
	];
}

function screenSection(doc) {
	const s = doc.screens;
	const lines = [
		"## Screenshots",
		"",
		`Each picture is the converged mean of ${s.samples} samples a pixel (stochastic filter, level 0: the ` +
			`material has one level), ${s.width} × ${s.height}, of the relief material on a flat sample ` +
			`(bench/between/planeGlb.js) at ${s.pxPerTexel} screen pixels a texel at the centre, ` +
			`one light ${doc.lightThetaDeg}° from the normal, 90° in azimuth from the view. ` +
			"0 steps is the viewer's path before issue 14 (the rectified tables read at the pixel's own uv, " +
			"no march, no shadowing); 8 steps is the fit's default; 32 steps is close to converged. The " +
			"differences are over the sample's pixels (not the background), of the displayed values. " +
			`${partLine(s, "Run")} docs/benchmarks.md ("Relief: grazing views and frame cost") says what ` +
			"the pictures show.",
		"",
	];
	for (const view of doc.views) {
		const cells = SCREEN_SETTINGS.map((setting) => {
			const shot = s.shots.find((x) => x.view === view.name && x.setting === setting.key);
			return shot ? `![${view.name}, ${setting.label}](${shot.file})` : "—";
		});
		lines.push(
			`### ${view.name}: ${view.thetaDeg}° from the normal`,
			"",
			`| ${SCREEN_SETTINGS.map((x) => x.label).join(" | ")} |`,
			`|${SCREEN_SETTINGS.map(() => "---|").join("")}`,
			`| ${cells.join(" | ")} |`,
			"",
		);
		const diffs = s.differences.filter((d) => d.view === view.name);
		if (!diffs.length) continue;
		lines.push(
			"| pictures compared | mean absolute difference (8-bit steps) | sample pixels changed by > 8 steps |",
			"|---|---|---|",
		);
		for (const d of diffs)
			lines.push(`| ${label(d.a)} against ${label(d.b)} | ${f1(d.mean)} | ${pct(d.changed)} |`);
		lines.push("", ...summary(diffs, view), "");
	}
	return lines;
}

function reliefText(r) {
	if (!r) return "**no relief** (not a relief material: the knobs change nothing)";
	return (
		`relief (method ${r.method ?? "rectified"}): height up to ${f2(r.heightMax)} texel widths, ` +
		`${r.steps ?? 8} steps recommended, ` +
		`${r.refinements ?? 4} refinements, shadowing ${r.shadowing}, softness ${r.softness} rad`
	);
}

function command(doc) {
	const s = doc.screens;
	const f = doc.frames;
	const parts = [];
	if (s) parts.push(`--size ${s.width}x${s.height} --samples ${s.samples} --px-per-texel ${s.pxPerTexel}`);
	else parts.push("--no-screens");
	if (f) {
		parts.push(`--time-size ${f.width}x${f.height} --passes ${f.passes.length}`);
		if (f.modes.includes("direct")) parts.push("--direct");
	} else parts.push("--no-frames");
	return `npm run bench:relief-frame -- ${parts.join(" ")}`;
}

/** Markdown of a run's document (see benchReliefFrame.mjs for its fields). */
export function reliefFrameReport(doc) {
	const relief = doc.materials.relief;
	const flat = doc.materials.flat;
	const lines = [
		"# Relief between the measured directions: grazing views and frame cost (issue 14)",
		"",
		`Made by \`${command(doc)}\` on ${doc.renderer}, ${doc.machine.cpus} CPU cores.`,
		"",
		"**These are SwiftShader figures: WebGL2 rendered on the CPU. No GPU was lent to this task**, so " +
			"the milliseconds say nothing about a GPU's; the ratios say what the march and the horizon term add " +
			"to the same shader on this renderer, where texture fetches and loops cost what they cost on a CPU.",
		"",
		"The material: the benchmark's independently made basket weave (bench/between/basket_weave.py) at " +
			`${relief.texels.width}², fitted with \`spmm fit --parallax on --shadowing on --relief-method rectified ` +
			"--clusters 8 --lpca 2 --levels 1` (reduced options, for speed) and packed at the full tier by " +
			`bench/between/makeReliefMaterial.py: ${relief.model.maxLobes} lobes at most, residual ` +
			`${relief.model.residual} with ${relief.model.lpcaComponents} LPCA components; ${reliefText(relief.relief)}. ` +
			`For reference, a material without relief: ${flat.name} (${flat.texels.width}², ` +
			`${flat.model.maxLobes} lobes, residual ${flat.model.residual} with ${flat.model.lpcaComponents} ` +
			"components), on the same sample and views.",
		"",
	];
	if (doc.frames) lines.push(...frameSection(doc));
	if (doc.screens) lines.push(...screenSection(doc));
	return `${lines.join("\n").trimEnd()}\n`;
}
