// The Markdown report of `npm run bench:loading` (bench/loading/benchLoading.mjs) from its JSON.

const s = (v) => (v === null ? "—" : `${v.toFixed(1)} s`);
const kb = (v) => (v === null ? "—" : `${Math.round(v / 1000)} kB`);
const pct = (v) => (v === null ? "—" : `${(100 * v).toFixed(1)} %`);
const ms = (v) => (v === null ? "—" : `${v.toFixed(0)} ms`);
const ratio = (a, b) => (a === null || b === null || b === 0 ? "—" : `${(a / b).toFixed(2)}×`);

/** @param {object} r - loading.json */
export function loadingReport(r) {
	const { streaming: on, oneTier: off, phone } = r;
	const net = r.network;
	const lines = [
		"# Loading on slow 4G (issue 16)",
		"",
		`Measured ${r.date} by \`npm run bench:loading${r.quick ? " -- --quick" : ""}\` on ${r.machine.cpus} CPUs (${r.machine.cpu}),`,
		`WebGL by ${r.machine.renderer}. The built app, served with gzip (text and the uncompressed binaries:`,
		`docs/deploy.md), cold cache, on emulated ${net.downloadBitsPerSecond / 1e6} Mbps down, ${net.uploadBitsPerSecond / 1e3} kbps up, ${net.latencyMs} ms latency; medians of ${on.runs} loads a mode, alternated.`,
		"The one-tier load is the same build with `viewer.streaming = false`: the materials load whole",
		"before the first frame, as they did before issue 16's streaming.",
		"",
		"| figure | streaming (two tiers) | one tier | ratio | aim |",
		"|---|---|---|---|---|",
		`| the last byte the first frame needs is in | ${s(on.firstBytesInS)} | ${s(off.firstBytesInS)} | ${ratio(on.firstBytesInS, off.firstBytesInS)} | |`,
		`| every slot has its material (\`preview\` event) | ${s(on.previewS)} | ${s(off.previewS)} | ${ratio(on.previewS, off.previewS)} | |`,
		`| time to the first frame with the real materials (drawn) | ${s(on.firstRealFrameS)} | ${s(off.firstRealFrameS)} | ${ratio(on.firstRealFrameS, off.firstRealFrameS)} | ≤ 4 s |`,
		`| the last byte of all is in | ${s(on.allBytesInS)} | ${s(off.allBytesInS)} | ${ratio(on.allBytesInS, off.allBytesInS)} | |`,
		`| time to full quality (first frame with every residual, drawn) | ${s(on.fullQualityS)} | ${s(off.fullQualityS)} | ${ratio(on.fullQualityS, off.fullQualityS)} | |`,
		`| bytes before the first real frame | ${kb(on.bytesBeforeFirstFrame)} (${pct(on.shareBeforeFirstFrame)}) | ${kb(off.bytesBeforeFirstFrame)} (${pct(off.shareBeforeFirstFrame)}) | | ≤ 15 % |`,
		`| bytes in all | ${kb(on.bytesTotal)} | ${kb(off.bytesTotal)} | | |`,
		`| JavaScript shipped, gzip -9 | ${kb(on.javascriptGzip)} | ${kb(off.javascriptGzip)} | | ≤ 250 kB |`,
		`| progress monotonic, every load | ${on.progressMonotonic ? "yes" : "no"} | ${off.progressMonotonic ? "yes" : "no"} | | |`,
		"",
		"Times are from the navigation's start, on the page's clock. The byte times are the network's",
		"(Resource Timing's responseEnd); the frame times are the `render` event of the frame, and",
		"include compiling the shaders and drawing the frame on the CPU (SwiftShader: seconds a frame at",
		"1280 × 800, where a GPU takes milliseconds), which also delays the page's handling of what has",
		"arrived while a frame is drawn.",
		"",
		"## Phone frame time",
		"",
		...(phone
			? [
					`390 × 844 CSS pixels at device pixel ratio ${phone.pixelRatio}: a ${phone.drawingBuffer[0]} × ${phone.drawingBuffer[1]} drawing buffer,`,
					`frame budget ${phone.frameBudgetMs} ms (the governor lowers the render scale while the camera moves).`,
					"",
					"| frames | median | render scale |",
					"|---|---|---|",
					`| interactive (${phone.interactiveMs.length} frames of a drag) | ${ms(phone.interactiveMedianMs)} | ${phone.renderScaleMedian ?? "—"} |`,
					`| still (the accumulation's first ${phone.stillMs.length} samples, full resolution) | ${ms(phone.stillMedianMs)} | 1 |`,
					"",
					"On SwiftShader, the CPU: a phone's GPU figures are not measured here (no device was lent).",
				]
			: ["Not measured in a `--quick` run."]),
	];
	if (r.screenshots.length) {
		lines.push("", "## Screenshots", "");
		lines.push("The built app at its default layout, 4 samples a pixel on the phone, 16 on the desktop.", "");
		for (const name of r.screenshots) lines.push(`![${name}](${name})`);
	}
	return `${lines.join("\n")}\n`;
}
