import { SETTINGS } from "./filteringSettings.js";

// The committed report of `npm run bench:filtering` (bench/results/filtering/report.md): issue
// 13's table for each view, the aims beside the measured figures, and the screenshots.

const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : String(x));
const f2 = (x) => x.toFixed(2);
const f4 = (x) => x.toFixed(4);

function viewTable(view) {
	const rows = [
		"| setting | PSNR vs reference (dB) | flicker under slow orbit (× reference's) | frame time / today's |",
		"|---|---|---|---|",
	];
	for (const [key, r] of Object.entries(view.settings)) {
		const label = key === "governor" ? "governor while dragging" : SETTINGS[key].label;
		const time = r.frameRatio === undefined ? "—" : f2(r.frameRatio);
		rows.push(
			`| ${label} | ${f1(r.psnr)} | ${f4(r.flicker)} (${f1(r.flicker / view.referenceFlicker)}×) | ${time} |`,
		);
	}
	return rows.join("\n");
}

/** Markdown of a run's document (see benchFiltering.mjs for its fields). */
export function filteringReport(doc) {
	const o = doc.options;
	const lines = [
		"# Filtering, antialiasing and the frame budget (issue 13)",
		"",
		`Made by \`npm run bench:filtering -- --size ${o.width}x${o.height} --reference ${o.referenceSamples} ` +
			`--bilinear-reference ${o.bilinearReferenceSamples}\` ` +
			`on ${doc.renderer}, ${doc.machine.cpus} CPU cores; ${doc.date}. The demo scene ` +
			`(public/scenes/demo.json) at ${o.width} × ${o.height}, three views on the ray through the centre of ` +
			"the demo view (bench/filtering/filteringViews.js).",
		"",
		`- **Reference**: ${o.referenceSamples} samples a pixel, jittered over the pixel, each evaluating the ` +
			"level-0 texel under its exact uv (the nearest filter), accumulated in float. The close-up also has a " +
			`bilinear-after-shading reference (${o.bilinearReferenceSamples} samples, each the bilinear blend of the four ` +
			"level-0 texels' shaded values).",
		"- **PSNR** is over the pixels the model covers, of the images as displayed (Neutral tone mapping, sRGB), " +
			"in float, peak 1 (bench/filtering/imageMetrics.js).",
		`- **Flicker**: the mean absolute frame-to-frame difference (display values) over ${o.orbitFrames} frames ` +
			`while the camera orbits ${o.orbitStepDeg}° a frame; in brackets, as a multiple of the reference ` +
			`sequence's (${o.flickerReferenceSamples} spp a frame).`,
		`- **Frame time**: median wall time of ${o.timeFrames} frames (a one-pixel readPixels waits for each), ` +
			"against today's frame (the scene rendered straight to the canvas, nearest texel), same view, same run. " +
			`The governor row is the median animation-frame time while dragging with a ${o.budgetMs} ms budget.`,
		"",
	];
	for (const view of doc.views) {
		lines.push(
			`## ${view.name}: ${f2(view.pxPerTexel)} screen pixels per texel (${view.material})`,
			"",
			viewTable(view),
			"",
		);
		if (view.bilinearPsnrOf)
			lines.push(
				"Against the bilinear-after-shading reference (no blocks): " +
					Object.entries(view.bilinearPsnrOf)
						.map(([key, p]) => `${SETTINGS[key].label} ${f1(p)} dB`)
						.join("; ") +
					".",
				"",
			);
		else if (view.bilinearPsnr !== undefined)
			lines.push(`Against the bilinear-after-shading reference, 64 spp: ${f1(view.bilinearPsnr)} dB.`, "");
		if (view.accumulatedToday !== undefined)
			lines.push(
				`Today's nearest sample rendered through the accumulation (float target, running mean, display pass): ` +
					`${f2(view.accumulatedToday)}× today's direct frame.`,
				"",
			);
		if (view.governor)
			lines.push(
				`Governor: render scales ${[...new Set(view.governor.scales)].join(", ")}; ` +
					`quality while dragging ${view.governor.qualities.join(", ")}.`,
				"",
			);
		lines.push(
			`| today | 64 spp, stochastic + pyramid |`,
			"|---|---|",
			`| ![today](${view.screenshots.today}) | ![new](${view.screenshots.acc64}) |`,
			"",
		);
	}
	lines.push(
		"## Aims (issue 13)",
		"",
		...doc.aims.map((a) => `- ${a.pass ? "met" : "**not met**"}: ${a.text}`),
		"",
	);
	return `${lines.join("\n")}\n`;
}
