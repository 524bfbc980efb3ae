#!/usr/bin/env node
// `npm run bench`: the four scalability studies of Silva et al. 2012 (section 4), side-by-side
// baselines and the speed/accuracy trade, timed in headless Chromium on bench/frame.html, plus
// the tool's cost and the same GLSL outside the browser. Writes OUT/bench.json, OUT/report.md and
// OUT/*.png, and prints a short table; docs/benchmarks.md says what each study measures and
// `--help` lists the options. The test command runs `--quick` once so that the benchmark cannot
// rot; `--junit` records that run as one test case, "it ran and wrote its JSON".
import { mkdirSync, readFileSync } from "node:fs";
import { cpus } from "node:os";
import { join } from "node:path";
import { benchDocument } from "./benchDocument.js";
import { materialFolder, prepareBTF, prepareTradeMaterial } from "./benchMaterials.js";
import { BENCH_USAGE, parseBenchOptions } from "./benchOptions.js";
import { DEMO_MATERIALS, plan, shareScenes } from "./benchPlan.js";
import { measureAccuracy } from "./measureAccuracy.js";
import { openFramePage } from "./openFramePage.js";
import { gpuStudy, toolStudy } from "./studiesOutsideBrowser.js";
import { timeScenes } from "./timeScenes.js";
import { rewriteReport, writeJunit, writePreviews, writeRun } from "./writeResults.js";

let options;
try {
	options = parseBenchOptions(process.argv.slice(2));
} catch (error) {
	console.error(`bench: ${error.message}\nRun with --help for usage.`);
	process.exit(2);
}
if (options.help) {
	console.log(BENCH_USAGE);
	process.exit(0);
}
if (options.report) {
	rewriteReport(options.report);
	process.exit(0);
}

const started = Date.now();
const { quick, size, rounds, frames, warmup, outDir, jsonPath } = options;
const main = options.material;
const btf = prepareBTF();
const trade = prepareTradeMaterial(btf, { quick });
const mainManifest = JSON.parse(readFileSync(join(materialFolder(main), "manifest.json"), "utf8"));
const rows = plan(trade, { quick, main, mainManifest });

const page = await openFramePage();
let results;
try {
	const device = await page.call("benchRenderer");
	console.log(
		`${device.renderer}; timer query: ${device.timerQuery ? "yes" : "no"}; ${size}² target, ${rounds} × ${frames} frames after ${warmup}`,
	);
	const scenes = shareScenes(rows, trade.manifest);
	const method = await timeScenes(page.call, rows, scenes, { size, warmup, rounds, frames, started });
	const accuracy = await measureAccuracy(page.call, rows, trade, size);
	results = { method, device, ...accuracy };
} finally {
	await page.close();
}

mkdirSync(outDir, { recursive: true });
const tool = quick || !options.tool ? null : toolStudy(outDir);
const gpu = gpuStudy(materialFolder(main), outDir, { quick });
const previews = writePreviews(results.previews, outDir);
const doc = benchDocument({
	options,
	started,
	ended: Date.now(),
	machine: { cpus: cpus().length, cpuModel: cpus()[0]?.model },
	main,
	demo: DEMO_MATERIALS,
	btf,
	trade,
	rows,
	results,
	tool,
	gpu,
	previews,
});
writeRun(doc, { outDir, jsonPath, plots: options.plots });
if (options.junit && !writeJunit(jsonPath, options.junit)) process.exitCode = 1;
