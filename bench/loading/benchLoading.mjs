#!/usr/bin/env node
// `npm run bench:loading`: issue 16's measurements of the built app on emulated slow 4G
// (1.6 Mbps down, 750 kbps up, 150 ms latency, puppeteer's emulateNetworkConditions), streaming
// the materials in two tiers against the one-tier load (viewer.streaming = false: the app as it
// loaded before issue 16's streaming), alternated in one run: time to the first frame with the real
// materials, time to full quality, bytes before that first frame, the JavaScript shipped (gzip);
// then the phone's frame time at 390 × 844, device pixel ratio 3, with the frame budget on, and
// the screenshots at 390 × 844 (DPR 3) and 1280 × 800. Writes OUT/loading.json, OUT/report.md
// and the screenshots; docs/benchmarks.md says what it measures; `--help` lists the options.
import { execFileSync } from "node:child_process";
import { mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { cpus, tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { gzipSync } from "node:zlib";
import { launchChromium } from "../../scripts/headless/launchChromium.js";
import { BIOME, REPO } from "../repoPaths.js";
import { loadingReport } from "./loadingReport.js";
import { installLoadHooks } from "./pageHooks.js";
import { serveStatic } from "./staticServer.js";

const USAGE = `usage: npm run bench:loading -- [options]

  --runs N        loads per mode on slow 4G, alternated (default 3; the median is reported)
  --out DIR       output folder (default bench/results/loading)
  --quick         one load per mode, no phone frames, no screenshots: checks the benchmark runs
  --help          this text`;

const SLOW_4G = { download: 1_600_000 / 8, upload: 750_000 / 8, latency: 150 }; // bytes/s, ms
const PHONE = { width: 390, height: 844, deviceScaleFactor: 3, isMobile: true, hasTouch: true };
const DESKTOP = { width: 1280, height: 800, deviceScaleFactor: 1 };

function parse(argv) {
	const o = { runs: 3, out: join(REPO, "bench/results/loading"), interactiveFrames: 20 };
	for (let i = 0; i < argv.length; i++) {
		const a = argv[i];
		const next = () => {
			if (i + 1 >= argv.length) throw new Error(`${a}: missing value`);
			return argv[++i];
		};
		if (a === "--help") o.help = true;
		else if (a === "--quick") Object.assign(o, { quick: true, runs: 1 });
		else if (a === "--runs") {
			const n = Number(next());
			if (!Number.isInteger(n) || n < 1) throw new Error(`--runs: ${argv[i]} is not a whole number ≥ 1`);
			o.runs = n;
		} else if (a === "--out") o.out = resolve(next());
		else throw new Error(`unknown option ${a}`);
	}
	return o;
}

let options;
try {
	options = parse(process.argv.slice(2));
} catch (error) {
	console.error(`bench:loading: ${error.message}\nRun with --help for usage.`);
	process.exit(2);
}
if (options.help) {
	console.log(USAGE);
	process.exit(0);
}

const median = (values) => {
	const v = values.filter((x) => x !== null && Number.isFinite(x)).sort((a, b) => a - b);
	if (!v.length) return null;
	const m = v.length >> 1;
	return v.length % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
};

/** Waits in the page for the load's end (full quality drawn) and returns the log and resources. */
async function finishedLoad(page) {
	await page.waitForFunction(
		() => window.loadLog?.fullQuality !== null || document.body.dataset.state === "error",
		{ timeout: 600_000, polling: 200 },
	);
	return page.evaluate(() => {
		const state = document.body.dataset.state;
		const resources = performance
			.getEntriesByType("resource")
			.map((r) => ({ name: new URL(r.name).pathname, bytes: r.transferSize, end: r.responseEnd }));
		const navigation = performance.getEntriesByType("navigation")[0];
		resources.push({ name: "/", bytes: navigation.transferSize, end: navigation.responseEnd });
		return { log: window.loadLog, resources, state, error: document.getElementById("error")?.textContent };
	});
}

/** Waits for the app's "ready" state; throws with the page's message when it reports an error. */
async function appReady(page) {
	await page.waitForFunction(() => document.body.dataset.state !== "loading", {
		timeout: 600_000,
		polling: 500,
	});
	const { state, error } = await page.evaluate(() => ({
		state: document.body.dataset.state,
		error: document.getElementById("error")?.textContent,
	}));
	if (state !== "ready") throw new Error(`the app reported an error: ${error}`);
}

/** One cold load of the app on slow 4G; its figures. */
async function slowLoad(browser, origin, streaming, jsBytes) {
	const context = await browser.createBrowserContext(); // its own, empty cache
	const page = await context.newPage();
	try {
		await page.setViewport(DESKTOP);
		await page.setCacheEnabled(false);
		await page.emulateNetworkConditions(SLOW_4G);
		await page.evaluateOnNewDocument(installLoadHooks, streaming);
		await page.goto(`${origin}/index.html`, { waitUntil: "domcontentloaded", timeout: 600_000 });
		const { log, resources, state, error } = await finishedLoad(page);
		if (state === "error") throw new Error(`the app reported an error: ${error}`);
		const before = (t) => resources.filter((r) => r.end <= t).reduce((sum, r) => sum + r.bytes, 0);
		const total = resources.reduce((sum, r) => sum + r.bytes, 0);
		const scripts = resources.filter((r) => r.name.endsWith(".js"));
		const progress = log.progress;
		const lastByte = (list) => Math.max(...list.map((r) => r.end)) / 1000;
		return {
			streaming,
			// The network's side, apart from the CPU's rendering: the last byte the first frame needed
			// (every response that ended before the "preview" event), and the last byte of all.
			firstBytesInS: lastByte(resources.filter((r) => r.end <= log.preview)),
			allBytesInS: lastByte(resources),
			previewS: log.preview / 1000,
			loadedS: log.loaded / 1000,
			firstRealFrameS: log.firstReal / 1000,
			fullQualityS: log.fullQuality / 1000,
			bytesBeforeFirstFrame: before(log.firstReal),
			bytesTotal: total,
			shareBeforeFirstFrame: before(log.firstReal) / total,
			javascriptTransferred: scripts.reduce((sum, r) => sum + r.bytes, 0),
			javascriptGzip: scripts.reduce((sum, r) => sum + (jsBytes.get(r.name) ?? 0), 0),
			requests: resources.length,
			progressMonotonic: progress.every((p, i) => i === 0 || p >= progress[i - 1]),
			progressEnd: progress.at(-1) ?? null,
		};
	} finally {
		await context.close();
	}
}

/** The phone's frame times at DPR 3 with the frame budget on: interactive and still frames. */
async function phoneFrames(origin, frames) {
	// A browser of its own: after the throttled loads' contexts, a page of the first browser got no
	// animation frames (seen in headless Chromium here), and the viewer draws only in them.
	const browser = await launchChromium({ protocolTimeout: 1_800_000 });
	const page = await browser.newPage();
	try {
		await page.bringToFront(); // a background tab gets no animation frames
		await page.setViewport(PHONE);
		await page.goto(`${origin}/index.html?samples=1`);
		await appReady(page);
		return await page.evaluate(async (count) => {
			const viewer = window.spmmViewer;
			const nextRender = () =>
				new Promise((resolve) =>
					viewer.addEventListener("render", ({ detail }) => resolve(detail), { once: true }),
				);
			const buffer = viewer.renderer.getDrawingBufferSize(new viewer.camera.position.constructor());
			const interactive = [];
			const scales = [];
			viewer.setInteracting(true);
			for (let i = 0; i < count; i++) {
				viewer.controls.update();
				viewer.requestRender();
				const detail = await nextRender();
				interactive.push(detail.frameMs);
				scales.push(viewer.getStats().renderScale);
			}
			viewer.setInteracting(false);
			// Each a first sample at full resolution (samples=1: the accumulation stops after one).
			const still = [];
			for (let i = 0; i < 3; i++) {
				viewer.requestRender();
				still.push((await nextRender()).frameMs);
			}
			const stats = viewer.getStats();
			return {
				drawingBuffer: [buffer.x, buffer.y],
				pixelRatio: stats.pixelRatio,
				frameBudgetMs: stats.frameBudgetMs,
				interactiveMs: interactive,
				renderScales: scales,
				stillMs: still,
			};
		}, frames);
	} finally {
		await browser.close();
	}
}

/**
 * A screenshot of the app at `viewport`, converged to `samples` a pixel (SwiftShader takes
 * seconds a frame at DPR 3: the scene's 64 would take many minutes).
 */
async function screenshot(origin, viewport, file, samples) {
	const browser = await launchChromium({ protocolTimeout: 1_800_000 }); // as phoneFrames
	const page = await browser.newPage();
	try {
		await page.bringToFront();
		await page.setViewport(viewport);
		await page.goto(`${origin}/index.html?samples=${samples}`);
		await appReady(page);
		await page.waitForFunction(() => window.spmmViewer.getStats().mode === "converged", {
			timeout: 600_000,
			polling: 500,
		});
		await page.screenshot({ path: file });
	} finally {
		await browser.close();
	}
}

const site = mkdtempSync(join(tmpdir(), "spmm-bench-loading-"));
try {
	console.log("bench:loading: building the app (vite build)…");
	execFileSync(
		join(REPO, "node_modules/.bin/vite"),
		["build", "--outDir", site, "--emptyOutDir", "--logLevel", "error"],
		{
			cwd: REPO,
			stdio: "inherit",
		},
	);
	// The JavaScript each page may load, gzip -9 (what a host serves it as: docs/deploy.md).
	const jsBytes = new Map();
	for (const name of execFileSync("find", [site, "-name", "*.js"], { encoding: "utf8" }).trim().split("\n"))
		jsBytes.set(name.slice(site.length), gzipSync(readFileSync(name), { level: 9 }).length);

	const server = await serveStatic(site);
	const browser = await launchChromium({ protocolTimeout: 1_800_000 });
	try {
		const runs = [];
		for (let i = 0; i < options.runs; i++)
			for (const streaming of i % 2 ? [false, true] : [true, false]) {
				const run = await slowLoad(browser, server.origin, streaming, jsBytes);
				console.log(
					`bench:loading: ${streaming ? "streaming" : "one tier "} run ${i + 1}: first real frame ${run.firstRealFrameS.toFixed(1)} s, full quality ${run.fullQualityS.toFixed(1)} s, ${(100 * run.shareBeforeFirstFrame).toFixed(1)} % of ${(run.bytesTotal / 1e6).toFixed(2)} MB before it`,
				);
				runs.push(run);
			}
		const summary = (streaming) => {
			const mine = runs.filter((r) => r.streaming === streaming);
			const pick = (key) => median(mine.map((r) => r[key]));
			return {
				runs: mine.length,
				firstBytesInS: pick("firstBytesInS"),
				allBytesInS: pick("allBytesInS"),
				previewS: pick("previewS"),
				loadedS: pick("loadedS"),
				firstRealFrameS: pick("firstRealFrameS"),
				fullQualityS: pick("fullQualityS"),
				bytesBeforeFirstFrame: pick("bytesBeforeFirstFrame"),
				bytesTotal: pick("bytesTotal"),
				shareBeforeFirstFrame: pick("shareBeforeFirstFrame"),
				javascriptGzip: pick("javascriptGzip"),
				javascriptTransferred: pick("javascriptTransferred"),
				progressMonotonic: mine.every((r) => r.progressMonotonic),
			};
		};
		let phone = null; // --quick leaves it out: at DPR 3 SwiftShader takes many seconds a frame
		if (!options.quick) {
			console.log("bench:loading: the phone's frame times (390 × 844, DPR 3)…");
			phone = await phoneFrames(server.origin, options.interactiveFrames);
		}
		mkdirSync(options.out, { recursive: true });
		const shots = [];
		if (!options.quick) {
			for (const [viewport, name, samples] of [
				[PHONE, "phone-390x844-dpr3.png", 4],
				[DESKTOP, "desktop-1280x800.png", 16],
			]) {
				await screenshot(server.origin, viewport, join(options.out, name), samples);
				shots.push(name);
			}
		}
		const result = {
			date: new Date().toISOString().slice(0, 10),
			machine: { cpus: cpus().length, cpu: cpus()[0]?.model ?? "unknown", renderer: "SwiftShader (CPU)" },
			network: {
				downloadBitsPerSecond: SLOW_4G.download * 8,
				uploadBitsPerSecond: SLOW_4G.upload * 8,
				latencyMs: SLOW_4G.latency,
			},
			quick: Boolean(options.quick),
			streaming: summary(true),
			oneTier: summary(false),
			runs,
			phone: phone && {
				...phone,
				interactiveMedianMs: median(phone.interactiveMs),
				stillMedianMs: median(phone.stillMs),
				renderScaleMedian: median(phone.renderScales),
			},
			screenshots: shots,
		};
		const json = join(options.out, "loading.json");
		writeFileSync(json, `${JSON.stringify(result, null, "\t")}\n`);
		execFileSync(BIOME, ["format", "--write", "--no-errors-on-unmatched", json], { stdio: "ignore" });
		writeFileSync(join(options.out, "report.md"), loadingReport(result));
		console.log(`bench:loading: wrote ${join(options.out, "loading.json")} and report.md`);
		console.log(loadingReport(result));
	} finally {
		await browser.close();
		await server.close();
	}
} finally {
	rmSync(site, { recursive: true, force: true });
}
