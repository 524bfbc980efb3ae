#!/usr/bin/env node
// `npm run bench:environment`: issue 15's measurements of the SPMMs under an environment
// (bench/environment/environmentPage.js in headless Chromium): accuracy of the median cut's
// lights and of the accumulated importance sampling against a Monte Carlo reference, frame times
// against one directional light, the cost of shadow maps and the contact shadow, and the
// environment's preprocessing at load. Writes OUT/environment.json, OUT/report.md and
// screenshots; docs/benchmarks.md says what it measures; `--help` lists the options.
import { execFileSync } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { cpus } from "node:os";
import { join, resolve } from "node:path";
import { openFramePage } from "../openFramePage.js";
import { BIOME, REPO } from "../repoPaths.js";
import { environmentReport } from "./environmentReport.js";

const USAGE = `usage: npm run bench:environment -- [options]

  --size WxH            canvas size of the accuracy and timing runs (default 160x120)
  --reference-frames N  frames of each half of the reference, 64 lights a frame (default 64:
                        2 × 63 × 64 = 8064 importance samples a pixel, plus the median cut)
  --time-frames N       frames timed per setting (default 7; the median is reported)
  --scenes LIST         sphere,shoe (default both)
  --out DIR             output folder (default bench/results/environment)
  --quick               a small, fast run (48x36, 4-frame references) that checks the benchmark runs
  --help                this text`;

function parse(argv) {
	const o = {
		width: 160,
		height: 120,
		referenceFrames: 64,
		timeFrames: 7,
		scenes: ["sphere", "shoe"],
		out: join(REPO, "bench/results/environment"),
	};
	for (let i = 0; i < argv.length; i++) {
		const a = argv[i];
		const next = () => {
			if (i + 1 >= argv.length) throw new Error(`${a}: missing value`);
			return argv[++i];
		};
		const count = (v) => {
			const n = Number(v);
			if (!Number.isInteger(n) || n < 2) throw new Error(`${a}: ${v} is not a whole number ≥ 2`);
			return n;
		};
		if (a === "--help") o.help = true;
		else if (a === "--quick")
			Object.assign(o, { quick: true, width: 48, height: 36, referenceFrames: 4, timeFrames: 2 });
		else if (a === "--size") {
			const m = /^(\d+)x(\d+)$/.exec(next());
			if (!m) throw new Error("--size: expected WxH, e.g. 160x120");
			o.width = Number(m[1]);
			o.height = Number(m[2]);
		} else if (a === "--reference-frames") o.referenceFrames = count(next());
		else if (a === "--time-frames") o.timeFrames = count(next());
		else if (a === "--scenes") {
			o.scenes = next().split(",");
			const bad = o.scenes.find((s) => !["sphere", "shoe"].includes(s));
			if (bad) throw new Error(`--scenes: unknown scene ${bad}; known: sphere, shoe`);
		} else if (a === "--out") o.out = resolve(next());
		else throw new Error(`unknown option ${a}`);
	}
	return o;
}

let options;
try {
	options = parse(process.argv.slice(2));
} catch (error) {
	console.error(`bench:environment: ${error.message}\nRun with --help for usage.`);
	process.exit(2);
}
if (options.help) {
	console.log(USAGE);
	process.exit(0);
}

const LIGHT_COUNTS = [4, 8, 16, 32];
const ACCUMULATED = [16, 64, 256];
const REFERENCE_LIGHTS = 64;
const log = (text) => console.log(`[bench:environment] ${text}`);
const o = options;
const accumulated = o.quick ? [2, 4] : ACCUMULATED;
mkdirSync(o.out, { recursive: true });
const page = await openFramePage("/bench/environment/environment.html");
const doc = { options: { ...o, out: undefined }, date: new Date().toISOString().slice(0, 10), scenes: [] };
const png = async (file, name, args) => {
	writeFileSync(join(o.out, file), Buffer.from(await page.call(name, args), "base64"));
	return file;
};
try {
	doc.machine = { cpus: cpus().length };
	for (const scene of o.scenes) {
		const started = Date.now();
		const loaded = await page.call("benchLoad", { scene, width: o.width, height: o.height });
		doc.renderer = loaded.renderer;
		const entry = { scene, slots: loaded.slots, medianCut: {}, accumulated: {}, frameMs: {} };
		log(`${scene}: reference, ${REFERENCE_LIGHTS} lights × ${o.referenceFrames} frames, twice`);
		entry.reference = await page.call("benchReference", {
			lights: REFERENCE_LIGHTS,
			frames: o.referenceFrames,
		});
		for (const n of LIGHT_COUNTS) {
			entry.medianCut[n] = await page.call("benchPsnr", { lights: n, sampling: "median-cut", samples: 1 });
			log(`${scene}: median cut ${n}: ${entry.medianCut[n].toFixed(2)} dB`);
		}
		for (const n of accumulated) {
			entry.accumulated[n] = await page.call("benchPsnr", { lights: 16, sampling: "accumulate", samples: n });
			log(`${scene}: accumulated ${n} frames of 16: ${entry.accumulated[n].toFixed(2)} dB`);
		}
		entry.screenshots = {
			medianCut16: await png(`${scene}-median-cut-16.png`, "benchAccuracyPng", {
				lights: 16,
				sampling: "median-cut",
				samples: 1,
			}),
		};
		const frame = (args) => page.call("benchFrame", { frames: o.timeFrames, ...args });
		const none = { envLights: 0, keyLight: false, keyShadow: false, contactShadow: false };
		entry.frameMs.oneLight = await frame({ ...none, keyLight: true });
		for (const n of LIGHT_COUNTS) entry.frameMs[`env${n}`] = await frame({ ...none, envLights: n });
		for (const k of [1, 2, 4])
			entry.frameMs[`env16shadows${k}`] = await frame({ ...none, envLights: 16, envShadows: k });
		entry.frameMs.keyShadowMap = await frame({ ...none, keyLight: true, keyShadow: true });
		entry.frameMs.contactShadow = await frame({ ...none, keyLight: true, contactShadow: true });
		entry.frameMs.demoLighting = await frame({
			envLights: 16,
			keyLight: true,
			keyShadow: true,
			contactShadow: true,
		});
		entry.contactShadowUpdateMs = await page.call("benchContactShadow", { repeats: o.quick ? 2 : 5 });
		log(`${scene}: frame times ${JSON.stringify(entry.frameMs)}`);
		if (scene === o.scenes[0]) {
			doc.preprocess = await page.call("benchPreprocess", { lights: 16, repeats: o.quick ? 2 : 5 });
			log(`preprocessing: ${JSON.stringify(doc.preprocess)}`);
		}
		doc.scenes.push(entry);
		log(`${scene}: done in ${((Date.now() - started) / 1000).toFixed(0)} s`);
	}
} finally {
	await page.close();
}

const file = join(o.out, "environment.json");
writeFileSync(file, `${JSON.stringify(doc, null, "\t")}\n`);
execFileSync(BIOME, ["format", "--write", "--no-errors-on-unmatched", file], { cwd: REPO, stdio: "ignore" });
const report = environmentReport(doc);
writeFileSync(join(o.out, "report.md"), report);
console.log(report);
