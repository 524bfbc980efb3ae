import { execFileSync, spawn } from "node:child_process";
import {
	cpSync,
	existsSync,
	mkdirSync,
	mkdtempSync,
	readdirSync,
	readFileSync,
	rmSync,
	writeFileSync,
} from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve } from "node:path";
import { decode } from "fast-png";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { renderImages } from "../../scripts/render/renderImages.js";
import { sphereGlb } from "./sphereGlb.js";

// Batch rendering (issue 17; docs/render.md, "Batch rendering"): one server, one Chromium, one
// page for many jobs, the same bytes as single renders, a failed job leaving the others done and
// named in summary.json, and the output formats. A sphere in one SPMM material at 64 × 48 and 2
// samples per pixel: SwiftShader on two cores is slow.
const SCRIPT = resolve("scripts/render.mjs");
const VIEWS = 20;

function render(args) {
	return new Promise((done, failed) => {
		const child = spawn(process.execPath, [SCRIPT, ...args], {
			env: { ...process.env, CHROME_PATH: inject("chromium") },
			stdio: ["ignore", "pipe", "pipe"],
		});
		let stderr = "";
		child.stderr.on("data", (chunk) => {
			stderr += chunk;
		});
		child.on("error", failed);
		child.on("close", (code) => done({ code, stderr }));
	});
}

/** A camera on a circle around the sphere, `i` of VIEWS, a little above it. */
const camera = (i) => {
	const angle = (2 * Math.PI * i) / VIEWS;
	return { position: [0.3 * Math.sin(angle), 0.08, 0.3 * Math.cos(angle)], target: [0, 0.04, 0], fovDeg: 30 };
};

/** What job `i` changes besides its camera: every few a background or a preset, as the command line has them. */
const extras = (i) => (i % 5 === 2 ? { background: "#203040" } : i % 5 === 4 ? { quality: "fast" } : {});
const extraArgs = (i) =>
	i % 5 === 2 ? ["--background", "#203040"] : i % 5 === 4 ? ["--quality", "fast"] : [];

describe("npm run render, batch mode", () => {
	let folder;
	const size = { width: 64, height: 48, samples: 2 };
	const sizeArgs = ["--width", "64", "--height", "48", "--samples", "2"];

	beforeAll(() => {
		process.env.CHROME_PATH = inject("chromium");
		folder = mkdtempSync(join(tmpdir(), "spmm-batch-"));
		mkdirSync(join(folder, "scenes"));
		mkdirSync(join(folder, "models"));
		writeFileSync(join(folder, "models", "sphere.glb"), sphereGlb({ slot: "fabric" }));
		cpSync("public/materials/demo-weave", join(folder, "materials", "weave"), { recursive: true });
		writeScene("sphere.json", {});
	});
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	function writeScene(name, changes) {
		const path = join(folder, "scenes", name);
		writeFileSync(
			path,
			JSON.stringify({
				format: "spmm-scene",
				version: 1,
				models: [{ id: "ball", url: "../models/sphere.glb" }],
				materials: [
					{ id: "weave", url: "../materials/weave/manifest.json" },
					{ id: "gone", url: "../materials/gone/manifest.json" },
				],
				assignments: [{ model: "ball", slot: "fabric", material: "weave" }],
				camera: camera(0),
				...changes,
			}),
		);
		return path;
	}

	it(`renders ${VIEWS} jobs of one scene in one browser, with the bytes of ${VIEWS} single renders`, async () => {
		const jobs = {
			defaults: { scene: "scenes/sphere.json", ...size },
			jobs: Array.from({ length: VIEWS }, (_, i) => ({
				out: `view-${i}.png`,
				camera: camera(i),
				...extras(i),
			})),
		};
		writeFileSync(join(folder, "jobs.json"), JSON.stringify(jobs));
		const out = join(folder, "batch");
		const started = Date.now();
		const batch = await render([join(folder, "jobs.json"), `${out}/`]);
		const seconds = (Date.now() - started) / 1000;
		expect(batch.code, batch.stderr).toBe(0);
		// Quiet by default: one summary line.
		expect(batch.stderr).toMatch(
			new RegExp(
				`^render: ${VIEWS} image\\(s\\) in [\\d.]+ s \\(median [\\d.]+ s/image after the first\\), 0 failed -> .*summary\\.json\\n$`,
			),
		);
		const summary = JSON.parse(readFileSync(join(out, "summary.json"), "utf8"));
		expect(summary).toMatchObject({ images: VIEWS, failed: 0, exitCode: 0 });
		expect(summary.jobs.map((j) => [j.index, j.out, j.exitCode])).toEqual(
			Array.from({ length: VIEWS }, (_, i) => [i, `view-${i}.png`, 0]),
		);
		expect(summary.medianMsAfterFirst).toBeGreaterThan(0);
		console.log(
			`${VIEWS} jobs in ${seconds.toFixed(1)} s; median after the first ${summary.medianMsAfterFirst} ms`,
		);
		expect(readdirSync(out).filter((name) => name.endsWith(".tmp"))).toEqual([]);
		// Views differ, and the same view renders the same bytes wherever it comes in the batch.
		const bytes = (i) => readFileSync(join(out, `view-${i}.png`));
		expect(new Set(Array.from({ length: VIEWS }, (_, i) => bytes(i).toString("base64"))).size).toBe(VIEWS);

		// The same 20 jobs, each in a page of its own (renderImages' freshPage: nothing loaded or
		// compiled is reused, as in a single render): the same bytes.
		const fresh = await renderImages(jobs, { baseDir: folder, freshPage: true });
		expect(fresh).toMatchObject({ images: VIEWS, failed: 0 });
		for (const job of fresh.jobs) expect(job.bytes.equals(bytes(job.index)), `job ${job.index}`).toBe(true);

		// And single renders (a browser each, as `npm run render` of one scene) of a scene file that
		// holds the job's camera, with the job's other changes as options: a spread of 2 (a
		// background, a preset; each starts Vite and Chromium: about 15 s here).
		for (const i of [7, 14]) {
			const own = writeScene(`view-${i}.json`, { camera: camera(i) });
			const single = join(folder, `single-${i}.png`);
			const result = await render([own, single, ...sizeArgs, "--root", folder, "--quiet", ...extraArgs(i)]);
			expect(result.code, result.stderr).toBe(0);
			expect(readFileSync(single).equals(bytes(i)), `job ${i}`).toBe(true);
		}
	}, 420_000); // 20 fresh pages and 2 browsers: about 2 minutes alone, more beside other work

	it("leaves the other jobs done when some fail, names them in summary.json, and writes each format", async () => {
		const progress = [];
		const result = await renderImages(
			{
				defaults: { scene: "scenes/sphere.json", ...size },
				jobs: [
					{ out: "plain.png" },
					{ out: "missing-material.png", assignments: [{ model: "ball", slot: "fabric", material: "gone" }] },
					{ out: "deep.png", format: "png16" },
					{ out: "bad-camera.png", camera: { position: [0, 0], target: [0, 0, 0], fovDeg: 30 } },
					{ out: "photo.jpg", jpegQuality: 0.9 },
					{ out: "clear.webp", background: "transparent" },
					{ out: "clear.png", background: "transparent" },
					{ out: "no-scene.png", scene: "scenes/nowhere.json" },
				],
			},
			{ baseDir: folder, onProgress: (job) => progress.push(job.index) },
		);
		expect(progress.sort()).toEqual([0, 1, 2, 3, 4, 5, 6, 7]);
		const byOut = Object.fromEntries(result.jobs.map((job) => [job.out, job]));
		expect(result).toMatchObject({ images: 5, failed: 3, exitCode: 4 }); // the highest code of a failure
		expect(byOut["missing-material.png"]).toMatchObject({ index: 1, exitCode: 4 });
		expect(byOut["missing-material.png"].error).toContain(
			"field materials/1/url: ../materials/gone/manifest.json not found",
		);
		expect(byOut["bad-camera.png"]).toMatchObject({ index: 3, exitCode: 3 });
		expect(byOut["bad-camera.png"].error).toMatch(/jobs\/3 .*field camera\/position/);
		expect(byOut["no-scene.png"]).toMatchObject({ index: 7, exitCode: 3 });
		expect(byOut["no-scene.png"].error).toContain("cannot read the scene file");

		const plain = PNG.sync.read(byOut["plain.png"].bytes);
		const deep = decode(byOut["deep.png"].bytes);
		expect([deep.width, deep.height, deep.depth, deep.channels]).toEqual([64, 48, 16, 4]);
		// The 16-bit picture is the 8-bit one with more bits: within a level or so of 8 bits.
		let worst = 0;
		for (let i = 0; i < plain.data.length; i++)
			worst = Math.max(worst, Math.abs(deep.data[i] / 257 - plain.data[i]));
		expect(worst).toBeLessThanOrEqual(1.5);
		expect(new Set(deep.data.filter((_, i) => i % 4 === 0).map((v) => v % 257)).size).toBeGreaterThan(1); // not 8 bits × 257

		// JPEG and WebP decode (OpenImageIO) to the size asked for, close to the PNG.
		writeFileSync(join(folder, "photo.jpg"), byOut["photo.jpg"].bytes);
		writeFileSync(join(folder, "clear.webp"), byOut["clear.webp"].bytes);
		const read = (file) =>
			JSON.parse(
				execFileSync(".venv/bin/python", [
					"-c",
					"import sys, json, OpenImageIO as o; b = o.ImageBuf(sys.argv[1]); s = b.spec(); p = b.get_pixels(o.UINT8); print(json.dumps([s.width, s.height, s.nchannels, p[0, 0].tolist(), p[24, 32].tolist()]))",
					join(folder, file),
				]).toString(),
			);
		const [jw, jh, , , jpegCentre] = read("photo.jpg");
		expect([jw, jh]).toEqual([64, 48]);
		const centre = 4 * (24 * 64 + 32);
		for (let c = 0; c < 3; c++) expect(Math.abs(jpegCentre[c] - plain.data[centre + c])).toBeLessThan(24);
		const [ww, wh, wc, webpCorner, webpCentre] = read("clear.webp");
		expect([ww, wh, wc]).toEqual([64, 48, 4]);
		expect(webpCorner[3]).toBe(0);
		expect(webpCentre[3]).toBe(255);

		// Transparent: alpha 0 in the corners, the sphere opaque.
		const clear = PNG.sync.read(byOut["clear.png"].bytes);
		for (const [x, y] of [
			[0, 0],
			[63, 0],
			[0, 47],
			[63, 47],
		])
			expect(clear.data[4 * (y * 64 + x) + 3]).toBe(0);
		expect(clear.data[centre + 3]).toBe(255);
		expect(plain.data[3]).toBe(255);
	});

	it("refuses a jobs file whose output leaves the folder, before the browser starts", async () => {
		writeFileSync(
			join(folder, "escape.json"),
			JSON.stringify({
				jobs: [
					{ scene: "scenes/sphere.json", out: "ok.png" },
					{ scene: "scenes/sphere.json", out: "../escape.png" },
				],
			}),
		);
		const result = await render([join(folder, "escape.json"), join(folder, "escaped")]);
		expect(result.code).toBe(3);
		expect(result.stderr).toContain("field jobs/1/out: ../escape.png leaves the output folder");
		expect(existsSync(join(folder, "escape.png"))).toBe(false);
		expect(existsSync(join(folder, "escaped", "ok.png"))).toBe(false);
	});
});
