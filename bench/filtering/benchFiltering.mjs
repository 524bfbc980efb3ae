#!/usr/bin/env node
// `npm run bench:filtering`: issue 13's measurements of texture filtering, antialiasing,
// accumulation and the frame governor on the demo scene, in headless Chromium
// (bench/filtering/filteringPage.js). Writes OUT/filtering.json, OUT/report.md and the
// screenshots of each view (today against 64 spp), and prints the table. docs/benchmarks.md says
// what it measures; `--help` lists the options.
import { execFileSync } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { cpus } from "node:os";
import { join, resolve } from "node:path";
import { openFramePage } from "../openFramePage.js";
import { BIOME, REPO } from "../repoPaths.js";
import { filteringReport } from "./filteringReport.js";
import { SETTINGS } from "./filteringSettings.js";

const USAGE = `usage: npm run bench:filtering -- [options]

  --size WxH          canvas size (default 200x150)
  --reference N       samples a pixel of the references (default 1024)
  --bilinear-reference N  samples a pixel of the close-up's bilinear reference (default 256;
                      each costs 4 texel evaluations, and the blend converges faster)
  --flicker-reference N  samples a frame of the reference orbit sequence (default 128)
  --orbit-frames N    frames of each orbit sequence (default 5)
  --time-frames N     frames timed per setting (default 15)
  --budget MS         the governor's frame budget (default 33)
  --out DIR           output folder (default bench/results/filtering)
  --quick             a small, fast run (64x48, 64-spp references) that checks the benchmark runs
  --help              this text`;

function parse(argv) {
	const o = {
		width: 200,
		height: 150,
		referenceSamples: 1024,
		bilinearReferenceSamples: 256,
		flickerReferenceSamples: 128,
		orbitFrames: 5,
		orbitStepDeg: 0.25,
		timeFrames: 15,
		budgetMs: 33,
		governorFrames: 12,
		out: join(REPO, "bench/results/filtering"),
	};
	const number = (flag, v) => {
		const n = Number(v);
		if (!Number.isFinite(n) || n <= 0) throw new Error(`${flag}: ${v} is not a positive number`);
		return n;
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
				width: 64,
				height: 48,
				referenceSamples: 64,
				bilinearReferenceSamples: 16,
				flickerReferenceSamples: 16,
				orbitFrames: 3,
				timeFrames: 3,
				governorFrames: 4,
			});
		else if (a === "--size") {
			const m = /^(\d+)x(\d+)$/.exec(next());
			if (!m) throw new Error(`--size: expected WxH, e.g. 200x150`);
			o.width = Number(m[1]);
			o.height = Number(m[2]);
		} else if (a === "--reference") o.referenceSamples = Math.round(number(a, next()));
		else if (a === "--bilinear-reference") o.bilinearReferenceSamples = Math.round(number(a, next()));
		else if (a === "--flicker-reference") o.flickerReferenceSamples = Math.round(number(a, next()));
		else if (a === "--orbit-frames") o.orbitFrames = Math.max(2, Math.round(number(a, next())));
		else if (a === "--time-frames") o.timeFrames = Math.round(number(a, next()));
		else if (a === "--budget") o.budgetMs = number(a, next());
		else if (a === "--out") o.out = resolve(next());
		else throw new Error(`unknown option ${a}`);
	}
	return o;
}

let options;
try {
	options = parse(process.argv.slice(2));
} catch (error) {
	console.error(`bench:filtering: ${error.message}\nRun with --help for usage.`);
	process.exit(2);
}
if (options.help) {
	console.log(USAGE);
	process.exit(0);
}

const log = (text) => console.log(`[bench:filtering] ${text}`);
const page = await openFramePage("/bench/filtering/filtering.html");
const doc = {
	options: { ...options, out: undefined },
	date: new Date().toISOString().slice(0, 10),
	views: [],
};
try {
	const loaded = await page.call("benchLoad", { width: options.width, height: options.height });
	doc.renderer = loaded.renderer;
	doc.machine = { cpus: cpus().length };
	mkdirSync(options.out, { recursive: true });
	const o = options;
	for (const view of loaded.views) {
		const started = Date.now();
		log(`${view.name}: ${view.pxPerTexel.toFixed(3)} px per texel; reference, ${o.referenceSamples} spp`);
		await page.call("benchReference", view.name, "nearest", o.referenceSamples);
		const referenceFlicker = await page.call(
			"benchFlicker",
			view.name,
			null,
			o.orbitFrames,
			o.orbitStepDeg,
			o.flickerReferenceSamples,
		);
		const today = await page.call("benchTime", view.name, "today", o.timeFrames, "direct");
		const settings = {};
		for (const key of ["today", "stochastic", "pyramid", "nearest64", "acc16", "acc64", "acc64level0"]) {
			log(`${view.name}: ${key}`);
			const r = {
				psnr: await page.call("benchPsnr", view.name, key),
				flicker: await page.call("benchFlicker", view.name, key, o.orbitFrames, o.orbitStepDeg),
			};
			if (key === "today") r.frameRatio = 1;
			else if (SETTINGS[key].samples === 1)
				r.frameRatio = (await page.call("benchTime", view.name, key, o.timeFrames, "sample")) / today;
			settings[key] = r;
		}
		const governor = await page.call(
			"benchGovernor",
			view.name,
			o.governorFrames,
			o.orbitStepDeg,
			o.budgetMs,
		);
		settings.governor = {
			psnr: governor.psnr,
			flicker: governor.flicker,
			frameRatio: governor.frameMs / today,
		};
		// Today's nearest sample through the accumulation (float target, running mean, display
		// pass): what the accumulation itself costs a frame, apart from the filter.
		const accumulatedToday =
			(await page.call("benchTime", view.name, "today", o.timeFrames, "sample")) / today;
		const entry = { ...view, todayMs: today, accumulatedToday, referenceFlicker, settings, governor };
		if (view.name === "close-up") {
			log("close-up: bilinear-after-shading reference");
			await page.call("benchReference", view.name, "bilinear", o.bilinearReferenceSamples);
			entry.bilinearPsnr = await page.call("benchPsnr", view.name, "acc64", "bilinear");
			entry.bilinearPsnrOf = {};
			for (const key of ["today", "nearest64", "acc64"])
				entry.bilinearPsnrOf[key] = await page.call("benchPsnr", view.name, key, "bilinear");
		}
		entry.screenshots = {};
		for (const key of ["today", "acc64"]) {
			const file = `${view.name}-${key}.png`;
			writeFileSync(
				join(o.out, file),
				Buffer.from(await page.call("benchScreenshot", view.name, key), "base64"),
			);
			entry.screenshots[key] = file;
		}
		doc.views.push(entry);
		log(`${view.name}: done in ${((Date.now() - started) / 1000).toFixed(0)} s`);
	}
} finally {
	await page.close();
}

const byName = Object.fromEntries(doc.views.map((v) => [v.name, v]));
const aims = [];
for (const v of doc.views) {
	const bound = v.name === "far" ? 40 : 35;
	aims.push({
		text: `${v.name}: 64 spp within ${bound} dB of the reference (${v.settings.acc64.psnr.toFixed(1)} dB)`,
		pass: v.settings.acc64.psnr >= bound,
	});
	aims.push({
		text: `${v.name}: a one-sample frame ≤ 1.15× today's (${v.settings.pyramid.frameRatio.toFixed(2)}×)`,
		pass: v.settings.pyramid.frameRatio <= 1.15,
	});
}
if (byName.far) {
	const ratio = byName.far.settings.today.flicker / byName.far.settings.acc64.flicker;
	aims.push({
		text: `far: flicker ≥ 4× lower than today's at 64 spp (${ratio.toFixed(1)}× lower)`,
		pass: ratio >= 4,
	});
}
if (byName["close-up"]?.bilinearPsnr !== undefined) {
	const p = byName["close-up"].bilinearPsnr;
	aims.push({
		text: `close-up: 64 spp ≥ 35 dB against bilinear after shading (${p.toFixed(1)} dB)`,
		pass: p >= 35,
	});
}
doc.aims = aims;

const jsonPath = join(options.out, "filtering.json");
writeFileSync(jsonPath, `${JSON.stringify(doc, null, 2)}\n`);
execFileSync(BIOME, ["format", "--write", "--no-errors-on-unmatched", jsonPath], { stdio: "ignore" });
const report = filteringReport(doc);
writeFileSync(join(options.out, "report.md"), report);
console.log(report);
