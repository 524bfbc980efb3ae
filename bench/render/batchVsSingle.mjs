#!/usr/bin/env node
// Seconds per image of npm run render's batch mode against single renders (issue 17, "Batch
// rendering": the aim is at most 2.5 s an image at 640 × 480 after the first, on the two-core
// CPU machine with SwiftShader). A batch of JOBS views of public/scenes/demo.json (--root public)
// with renderImages, then SINGLES single renders (a server and a browser each, as
// `npm run render -- scene.json out.png` runs), in one run; prints the medians, and JSON with
// --json.
//
//   node bench/render/batchVsSingle.mjs [--jobs 10] [--singles 3] [--samples 1] [--width 640 --height 480] [--dist]
import { resolve } from "node:path";
import { parseArgs } from "node:util";
import { median, renderImages } from "../../scripts/render/renderImages.js";

const { values } = parseArgs({
	options: {
		jobs: { type: "string", default: "10" },
		singles: { type: "string", default: "3" },
		samples: { type: "string", default: "1" },
		width: { type: "string", default: "640" },
		height: { type: "string", default: "480" },
		dist: { type: "boolean", default: false },
		json: { type: "boolean", default: false },
	},
});
const count = Number(values.jobs);
const size = { width: Number(values.width), height: Number(values.height), samples: Number(values.samples) };
const root = resolve("public");
const options = { baseDir: root, root, dist: values.dist, timeoutMs: 300_000 };

/** The demo's camera turned around the shoe: view `i` of `n`. */
function view(i, n) {
	const angle = (2 * Math.PI * i) / n;
	const [x, z] = [0.3, 0.36];
	const radius = Math.hypot(x, z);
	const start = Math.atan2(x, z);
	return {
		position: [radius * Math.sin(start + angle), 0.15, radius * Math.cos(start + angle)],
		target: [0, 0.04, 0],
		fovDeg: 30,
	};
}

const jobs = Array.from({ length: count }, (_, i) => ({
	scene: "scenes/demo.json",
	out: `view-${i}.png`,
	camera: view(i, count),
	...size,
}));

const t0 = Date.now();
const batch = await renderImages({ jobs }, options);
const batchSeconds = (Date.now() - t0) / 1000;
if (batch.exitCode !== 0)
	throw new Error(`the batch failed: ${JSON.stringify(batch.jobs.map(({ bytes, ...j }) => j))}`);

const singles = [];
for (let i = 0; i < Number(values.singles); i++) {
	const start = Date.now();
	const single = await renderImages({ jobs: [jobs[i]] }, options);
	if (single.exitCode !== 0) throw new Error(`single ${i} failed: ${single.jobs[0].error}`);
	const same = single.jobs[0].bytes.equals(batch.jobs[i].bytes);
	singles.push({ seconds: (Date.now() - start) / 1000, same });
}

const result = {
	size,
	jobs: count,
	batchSeconds,
	batchFirstSeconds: batch.jobs[0].ms / 1000,
	batchMedianAfterFirstSeconds: batch.medianMsAfterFirst / 1000,
	batchPerImage: batch.jobs.map((j) => j.ms / 1000),
	singleMedianSeconds: median(singles.map((s) => s.seconds)),
	singles: singles.map((s) => s.seconds),
	singlesSameBytes: singles.every((s) => s.same),
	dist: values.dist,
};
if (values.json) console.log(JSON.stringify(result, null, "\t"));
else {
	const f = (x) => `${x.toFixed(1)} s`;
	console.log(
		`${size.width}×${size.height}, ${size.samples} sample(s)${values.dist ? ", --dist" : ""}: batch of ${count} in ${f(batchSeconds)} (first ${f(result.batchFirstSeconds)}, median ${f(result.batchMedianAfterFirstSeconds)}/image after it); single renders: median ${f(result.singleMedianSeconds)}/image (${singles.length}, same bytes: ${result.singlesSameBytes})`,
	);
}
