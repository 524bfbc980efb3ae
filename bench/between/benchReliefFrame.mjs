#!/usr/bin/env node
// `npm run bench:relief-frame`: issue 14's screenshots of a grazing view with and without the
// parallax march and the horizon shadowing, and the frame cost of relief, in headless Chromium
// (bench/between/reliefPage.js). The material is the benchmark's basket weave at 64², fitted with
// relief and packed by bench/between/makeReliefMaterial.py (run first; its steps are cached).
// Writes OUT/frame.json, OUT/frame.md and OUT/grazing-*.png and prints the table.
// docs/benchmarks.md says what it measures; `--help` lists the options.
import { execFileSync } from "node:child_process";
import { existsSync, mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { cpus, loadavg } from "node:os";
import { join, relative, resolve } from "node:path";
import { openFramePage } from "../openFramePage.js";
import { BIOME, PYTHON, REPO } from "../repoPaths.js";
import { reliefFrameReport } from "./reliefFrameReport.js";
import { SCREEN_SETTINGS, screenFile, TIMED_SETTINGS } from "./reliefSettings.js";
import { screenDifferences } from "./screenDifferences.js";

const USAGE = `usage: npm run bench:relief-frame -- [options]

  --size WxH          the screenshots' size (default 320x240)
  --samples N         samples a pixel of the screenshots (default 64)
  --time-size WxH     the timed frames' size, the same framing (default 200x150)
  --passes N          timing passes, each one frame of every setting in every view (default 25)
  --direct            also time the material's pass alone (the scene straight to the canvas)
  --px-per-texel N    screen pixels on a texel at the view's target in the screenshots (default 5)
  --material DIR      the packed relief material (default test-results/relief-basket/material,
                      made by bench/between/makeReliefMaterial.py when missing)
  --flat DIR          the material without relief, for reference (default public/materials/demo-weave)
  --no-screens        no screenshots
  --no-frames         no timing
  --out DIR           output folder (default bench/results/between; with --quick
                      test-results/relief-frame-quick)
  --quick             a small, fast run (128x96 and 64x48, 4 spp, 3 passes) that checks it runs
  --help              this text`;

function parse(argv) {
	const o = {
		width: 320,
		height: 240,
		samples: 64,
		timeWidth: 200,
		timeHeight: 150,
		passes: 25,
		modes: ["sample"],
		pxPerTexel: 5,
		material: join(REPO, "test-results/relief-basket/material"),
		flat: join(REPO, "public/materials/demo-weave"),
		screens: true,
		timing: true,
	};
	const number = (flag, v) => {
		const n = Number(v);
		if (!Number.isFinite(n) || n <= 0) throw new Error(`${flag}: ${v} is not a positive number`);
		return n;
	};
	const size = (flag, v) => {
		const m = /^(\d+)x(\d+)$/.exec(v);
		if (!m || Number(m[1]) < 16 || Number(m[2]) < 16 || Number(m[1]) > 4096 || Number(m[2]) > 4096)
			throw new Error(`${flag}: expected WxH from 16 to 4096 each, e.g. 320x240; got ${v}`);
		return [Number(m[1]), Number(m[2])];
	};
	for (let i = 0; i < argv.length; i++) {
		const a = argv[i];
		const next = () => {
			if (i + 1 >= argv.length) throw new Error(`${a}: missing value`);
			return argv[++i];
		};
		if (a === "--help") o.help = true;
		else if (a === "--quick")
			Object.assign(o, {
				quick: true,
				width: 128,
				height: 96,
				timeWidth: 64,
				timeHeight: 48,
				samples: 4,
				passes: 3,
			});
		else if (a === "--size") [o.width, o.height] = size(a, next());
		else if (a === "--time-size") [o.timeWidth, o.timeHeight] = size(a, next());
		else if (a === "--direct") o.modes = ["sample", "direct"];
		else if (a === "--samples") o.samples = Math.round(number(a, next()));
		else if (a === "--passes") o.passes = Math.round(number(a, next()));
		else if (a === "--px-per-texel") o.pxPerTexel = number(a, next());
		else if (a === "--material") o.material = resolve(next());
		else if (a === "--flat") o.flat = resolve(next());
		else if (a === "--no-screens") o.screens = false;
		else if (a === "--no-frames") o.timing = false;
		else if (a === "--out") o.out = resolve(next());
		else throw new Error(`unknown option ${a}`);
	}
	// A quick run never writes over the committed results.
	o.out ??= join(REPO, o.quick ? "test-results/relief-frame-quick" : "bench/results/between");
	return o;
}

let options;
try {
	options = parse(process.argv.slice(2));
} catch (error) {
	console.error(`bench:relief-frame: ${error.message}\nRun with --help for usage.`);
	process.exit(2);
}
if (options.help) {
	console.log(USAGE);
	process.exit(0);
}

const log = (text) => console.log(`[bench:relief-frame] ${text}`);
const o = options;
const defaultMaterial = join(REPO, "test-results/relief-basket/material");
if (!existsSync(join(o.material, "manifest.json"))) {
	if (o.material !== defaultMaterial) {
		console.error(`bench:relief-frame: --material ${o.material}: no manifest.json there`);
		process.exit(2);
	}
	log("making the relief material (bench/between/makeReliefMaterial.py)");
	execFileSync(PYTHON, [join(REPO, "bench/between/makeReliefMaterial.py")], { stdio: "inherit" });
}
for (const [flag, dir] of [
	["--material", o.material],
	["--flat", o.flat],
]) {
	if (relative(REPO, dir).startsWith(".."))
		throw new Error(`bench:relief-frame: ${flag} ${dir}: must lie inside the repository (Vite serves it)`);
}
const url = (dir) => `/${relative(REPO, join(dir, "manifest.json")).split("\\").join("/")}`;

const jsonPath = join(o.out, "frame.json");
// A run of one part (--no-screens, --no-frames) keeps the other part of the last run in OUT,
// when that run showed the same material from the same views.
const previous = existsSync(jsonPath) ? JSON.parse(readFileSync(jsonPath, "utf8")) : {};
const page = await openFramePage("/bench/between/relief.html");
const doc = {
	date: new Date().toISOString().slice(0, 10),
	material: relative(REPO, o.material),
	flat: relative(REPO, o.flat),
	machine: { cpus: cpus().length },
};
// Where the machine's load stood when a part started: other jobs share its cores.
const load = () => Number(loadavg()[0].toFixed(2));
try {
	const loaded = await page.call("benchLoad", {
		width: o.timeWidth,
		height: o.timeHeight,
		screenHeight: o.height,
		reliefUrl: url(o.material),
		flatUrl: url(o.flat),
		pxPerTexel: o.pxPerTexel,
	});
	Object.assign(doc, loaded);
	mkdirSync(o.out, { recursive: true });
	if (o.screens) {
		const started = Date.now();
		const part = { date: doc.date, loadAverage1Min: load(), width: o.width, height: o.height };
		Object.assign(part, { samples: o.samples, pxPerTexel: o.pxPerTexel, shots: [] });
		for (const view of loaded.views) {
			for (const setting of SCREEN_SETTINGS) {
				const t = Date.now();
				const knobs = await page.call("benchSetting", setting.variant, setting.steps);
				const file = screenFile(view, setting);
				const size = { width: o.width, height: o.height, samples: o.samples };
				const png = Buffer.from(await page.call("benchScreenshot", setting, view.name, size), "base64");
				writeFileSync(join(o.out, file), png);
				part.shots.push({ view: view.name, thetaDeg: view.thetaDeg, setting: setting.key, knobs, file });
				log(`${file}: ${((Date.now() - t) / 1000).toFixed(1)} s`);
			}
		}
		part.wallSeconds = Math.round((Date.now() - started) / 1000);
		doc.screens = part;
		save(); // a later failure keeps the pictures' document
	}
	if (o.timing) {
		const started = Date.now();
		const part = { date: doc.date, loadAverage1Min: load(), width: o.timeWidth, height: o.timeHeight };
		const names = loaded.views.map((v) => v.name);
		const knobs = {};
		for (const s of TIMED_SETTINGS) knobs[s.key] = await page.call("benchSetting", s.variant, s.steps);
		// Two untimed frames of everything first: they compile each variant's program.
		await page.call("benchPass", TIMED_SETTINGS, names, o.modes, 2);
		// A pass is one frame of every setting in every view and mode, so that the load of the
		// other jobs on the machine, which drifts over seconds, falls on every setting alike; the
		// order turns by one setting a pass, so that none always follows the same one.
		const passes = [];
		for (let p = 0; p < o.passes; p++) {
			const k = p % TIMED_SETTINGS.length;
			const order = [...TIMED_SETTINGS.slice(k), ...TIMED_SETTINGS.slice(0, k)];
			passes.push(await page.call("benchPass", order, names, o.modes));
			if ((p + 1) % 5 === 0 || p + 1 === o.passes)
				log(`pass ${p + 1} of ${o.passes} done at ${((Date.now() - started) / 1000).toFixed(0)} s`);
		}
		part.wallSeconds = Math.round((Date.now() - started) / 1000);
		Object.assign(part, { modes: o.modes, knobs, passes, summary: summarise(passes, names, o.modes) });
		doc.frames = part;
	}
	console.log(save());
} finally {
	await page.close();
}

/** Writes OUT/frame.json and OUT/frame.md of what the run has (and kept); returns the report. */
function save() {
	const same =
		previous.material === doc.material && JSON.stringify(previous.views) === JSON.stringify(doc.views);
	for (const key of ["screens", "frames"]) {
		if ((o.screens && key === "screens") || (o.timing && key === "frames") || !previous[key]) continue;
		if (same) doc[key] = previous[key];
		else log(`${jsonPath}: its ${key} are of another material or views; left out`);
	}
	if (doc.screens) doc.screens.differences = screenDifferences(doc.screens.shots, doc.views, o.out);
	writeFileSync(jsonPath, `${JSON.stringify(doc, null, 2)}\n`);
	execFileSync(BIOME, ["format", "--write", "--no-errors-on-unmatched", jsonPath], { stdio: "ignore" });
	const report = reliefFrameReport(doc);
	writeFileSync(join(o.out, "frame.md"), report);
	return report;
}

/**
 * {setting: {"view/mode": {ms, fastestMs, ratio, ratioLow, ratioHigh}}}: the median and the
 * fastest of a setting's frame times over the passes, and the median of its ratio to 0 steps in
 * the same pass, view and mode, with that ratio's quartiles (the spread the machine's load gives).
 */
function summarise(passes, names, modes) {
	const quantile = (xs, q) => {
		const s = [...xs].sort((a, b) => a - b);
		const at = q * (s.length - 1);
		const lo = Math.floor(at);
		return s[lo] + (s[Math.min(lo + 1, s.length - 1)] - s[lo]) * (at - lo);
	};
	const out = {};
	for (const setting of TIMED_SETTINGS) {
		const entry = {};
		for (const name of names) {
			for (const mode of modes) {
				const key = `${name}/${mode}`;
				const ms = passes.map((p) => p[setting.key][key]);
				const ratios = passes.map((p) => p[setting.key][key] / p.steps0[key]);
				entry[key] = {
					ms: quantile(ms, 0.5),
					fastestMs: Math.min(...ms),
					ratio: quantile(ratios, 0.5),
					ratioLow: quantile(ratios, 0.25),
					ratioHigh: quantile(ratios, 0.75),
				};
			}
		}
		out[setting.key] = entry;
	}
	return out;
}
