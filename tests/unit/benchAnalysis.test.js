import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import {
	aims,
	fitLine,
	knobBytes,
	paretoFront,
	quantile,
	reportLevel,
	spread,
	summarise,
} from "../../bench/analysis.js";
import { benchDocument, junitReport, previewFile, sizeAim } from "../../bench/benchDocument.js";
import { markdownReport, shortTable } from "../../bench/report.js";
import { spmmDefines } from "../../src/material/spmmDefines.js";

const manifest = JSON.parse(readFileSync("public/materials/demo-weave/manifest.json", "utf8"));

describe("bench analysis", () => {
	it("takes quantiles as numpy does (linear between order statistics)", () => {
		expect(quantile([3, 1, 2], 0.5)).toBe(2);
		expect(quantile([1, 2, 3, 4], 0.5)).toBe(2.5);
		expect(quantile([0, 10], 0.1)).toBeCloseTo(1);
		expect(quantile([], 0.5)).toBeNaN();
		expect(spread([5, 1, 3, 2, 4])).toEqual({ medianMs: 3, p10Ms: 1.4, p90Ms: 4.6, n: 5 });
	});

	it("fits lines by least squares", () => {
		const line = fitLine([1, 2, 3, 4], [3, 5, 7, 9]);
		expect(line.slope).toBeCloseTo(2);
		expect(line.intercept).toBeCloseTo(1);
		expect(line.r2).toBeCloseTo(1);
		expect(fitLine([1, 1], [2, 4]).slope).toBe(0);
	});

	it("counts the bytes a knob setting reads from the manifest's texture sizes", () => {
		const t = manifest.textures;
		const directions = manifest.files.find((f) => f.path === "directions.json").bytes;
		const base =
			t.texels.width * t.texels.height * 2 + t.lobeTable.width * t.lobeTable.height * 8 + directions;
		const lobes = t.lobes.width * t.lobes.height * 8;
		const layer = t.residual.width * t.residual.height * 6;
		const c = manifest.clusters;
		expect(knobBytes(manifest, { maxLobes: 1, residual: "none", lpcaComponents: 0 })).toBe(base + lobes);
		expect(knobBytes(manifest, { maxLobes: 3, residual: "mean", lpcaComponents: 0 })).toBe(
			base + 3 * lobes + c * layer,
		);
		expect(knobBytes(manifest, { maxLobes: 3, residual: "lpca", lpcaComponents: 2 })).toBe(
			base + 3 * lobes + 3 * c * layer + t.lpca.width * t.lpca.height * 8,
		);
	});

	it("maps knobs to the fit report's levels", () => {
		expect(reportLevel({ maxLobes: 4, residual: "none", lpcaComponents: 0 }, 4)).toBe("lobes");
		expect(reportLevel({ maxLobes: 4, residual: "lpca", lpcaComponents: 0 }, 4)).toBe("mean");
		expect(reportLevel({ maxLobes: 4, residual: "lpca", lpcaComponents: 3 }, 4)).toBe("lpca3");
		expect(reportLevel({ maxLobes: 2, residual: "lpca", lpcaComponents: 3 }, 4)).toBeNull();
	});

	it("keeps the points no other point beats in both time and error", () => {
		const points = [
			{ time: 1, error: 1 },
			{ time: 2, error: 0.5 },
			{ time: 2, error: 2 },
			{ time: 0.5, error: 3 },
		];
		expect(paretoFront(points)).toEqual([0, 1, 3]);
	});

	it("passes the unoptimised knob through to SPMM_UNOPTIMISED, and only when asked", () => {
		expect(spmmDefines(manifest).defines.SPMM_UNOPTIMISED).toBeUndefined();
		expect(spmmDefines(manifest, { unoptimised: true }).defines.SPMM_UNOPTIMISED).toBe(7);
		expect(spmmDefines(manifest, { unoptimised: 4 }).defines.SPMM_UNOPTIMISED).toBe(4);
		expect(spmmDefines(manifest, { unoptimised: 8 }).defines.SPMM_UNOPTIMISED).toBe(8);
		expect(() => spmmDefines(manifest, { unoptimised: 16 })).toThrow(/bit flags/);
		expect(spmmDefines(manifest, { unoptimised: true }).knobs).toEqual(spmmDefines(manifest).knobs);
	});
});

describe("bench summary and report", () => {
	const row = (id, study, timeMs, extra = {}) => ({
		id,
		study,
		name: id,
		timeMs,
		p10Ms: timeMs * 0.9,
		p90Ms: timeMs * 1.1,
		wall: { medianMs: timeMs },
		coverage: 0.78,
		triangles: 12288,
		...extra,
	});
	const image = (psnrDb) => ({ psnrDb, rmse: 10 ** (-psnrDb / 20) });
	const rows = [
		row("full-1", "presets", 100),
		row("balanced-1", "presets", 90),
		row("fast-1", "presets", 50),
		row("lobes-1", "presets", 60),
		row("base-1", "presets", 20),
		row("physical-1", "baselines", 40),
		row("physical-textured-1", "baselines", 45),
		row("stage-no-tonemap", "stages", 95, { config: { lights: 1 } }),
		row("stage-hoisted-4", "stages", 200, { config: { lights: 4 } }),
		row("btf-1", "baselines", 30),
		row("shoe-front-plain", "prepass", 50, { config: { view: [1, 0, 0] }, shadedPerPixel: 1.25 }),
		row("shoe-front-prepass", "prepass", 60, {
			config: { view: [1, 0, 0], prepass: true },
			image: { rmse: 0 },
		}),
		row("coverage-0.25", "coverage", 40, { x: 0.25, coverage: 0.25 }),
		row("coverage-1", "coverage", 120, { x: 1, coverage: 1 }),
		...[1, 2, 4].map((n) => row(`lights-${n}`, "lights", 100 + 20 * (n - 1), { x: n })),
		...[1, 2, 4].map((n) => row(`lights-physical-${n}`, "lights-physical", 40 + 10 * (n - 1), { x: n })),
		...[7, 1, 2, 4, 8].map((f) => row(`unopt-${f}-4`, "unoptimised", 160 + f * 10, { x: f })),
		row("trade-full", "trade", 80, { image: image(40), bytes: 1000, heldOutPsnrDb: 35 }),
		row("trade-fast", "trade", 30, { image: image(39.5), bytes: 400, heldOutPsnrDb: 33 }),
		row("trade-lobes", "trade", 25, { image: image(30), bytes: 100 }),
	];
	const summary = summarise(rows, { unoptimisedLights: [4] });

	it("gives relative slopes, ratios and each optimisation's gain", () => {
		expect(summary.studies.lights.relativeSlope).toBeCloseTo(0.2);
		expect(summary.studies.coverage.slope).toBeCloseTo(80 / 0.75);
		expect(summary.baselines.fullToPhysical).toBeCloseTo(2.5);
		expect(summary.baselines.fullToTextured).toBeCloseTo(100 / 45);
		expect(summary.baselines.presetsToTextured.fast).toBeCloseTo(50 / 45);
		const stages = Object.fromEntries(summary.stages.map((r) => [r.id, r]));
		expect(stages["stage-no-tonemap"].saved).toBeCloseTo(0.05);
		expect(stages["stage-hoisted-4"].timeRatio).toBeCloseTo(200 / 160); // against the 4-light frame
		expect(stages["lobes-1"].timeRatio).toBeCloseTo(0.6);
		expect(stages["base-1"].saved).toBeCloseTo(0.8);
		expect(summary.baselines.residualToLobes).toBeCloseTo(1);
		expect(summary.prepass).toEqual([
			expect.objectContaining({ plainMs: 50, prepassMs: 60, shadedPerPixel: 1.25, imageRmse: 0 }),
		]);
		expect(summary.prepass[0].timeRatio).toBeCloseTo(1.2);
		expect(summary.baselines.extraLight[4]).toBeCloseTo(0.2);
		expect(summary.optimisations[4].unoptimisedToOptimised).toBeCloseTo(230 / 160);
		expect(summary.optimisations[4].hullCircle).toBeCloseTo(240 / 160);
		expect(summary.trade.map((r) => r.pareto ?? false)).toEqual([true, true, true]);
		expect(summary.trade[1].psnrLostDb).toBeCloseTo(0.5);
	});

	it("judges the performance aims", () => {
		const result = aims(summary, { bytes: 9.12e6, figure: "9.12 MB" });
		expect(result.map((a) => a.met)).toEqual([false, true, true, false, true]);
		expect(result[0].figure).toBe("2.22× (2.50× the untextured one)");
		expect(result[1].figure).toMatch(/trade-fast: 0.67×, 0.50 dB lost/);
		expect(result[2].figure).toMatch(/^worst 0\.200× at [24] lights \(fitted slope 0\.200×\)$/);
		// one marginal above 0.35 fails the aim although the fitted slope would pass it
		const steep = summarise(
			rows.map((r) => (r.id === "lights-2" ? { ...r, timeMs: 140 } : r)),
			{ unoptimisedLights: [4] },
		);
		expect(aims(steep, null)[2]).toMatchObject({
			met: false,
			figure: expect.stringMatching(/^worst 0\.400× at 2 lights/),
		});
	});

	it("writes a Markdown report and a short table", () => {
		const doc = {
			quick: true,
			date: "2026-01-01T00:00:00Z",
			seconds: 60,
			machine: { cpus: 2, cpuModel: "cpu", renderer: "SwiftShader" },
			timing: { method: "wall", note: "wall", frames: 3, rounds: 1, warmup: 1, size: 128 },
			materials: {
				main: "/materials/corduroy/manifest.json",
				trade: { url: "t", manifest: { maxLobes: 4, lpcaComponents: 4 }, tiers: { full: 1e6 } },
				btf: { width: 16, lights: 81, views: 81 },
			},
			summary,
			aims: aims(summary, null),
			tool: null,
			rows,
		};
		const md = markdownReport(doc, {
			plots: ["studies.png"],
			previews: { "raw BTF": "preview-raw-btf.png" },
		});
		expect(md).toMatch(/^# Benchmark report/);
		expect(md).toMatch(/relative\s+only/);
		expect(md).toMatch(/!\[the four studies\]\(studies\.png\)/);
		expect(md).not.toMatch(/pareto\.png/);
		expect(md).toMatch(/\| trade-fast \| 0\.38 \|/);
		expect(md).toMatch(/## Where the time goes/);
		expect(md).toMatch(/\| stage-no-tonemap \| 0\.95× \| 5\.0 % \|/);
		expect(shortTable(doc)).toMatch(/full \/ MeshPhysicalMaterial textured: 2\.22×, untextured: 2\.50×/);
	});

	const run = (extra = {}) =>
		benchDocument({
			options: { quick: true, rounds: 3, frames: 2, warmup: 1, size: 128 },
			started: Date.parse("2026-01-01T00:00:00Z"),
			ended: Date.parse("2026-01-01T00:01:30Z"),
			machine: { cpus: 2, cpuModel: "cpu" },
			main: "/materials/corduroy/manifest.json",
			demo: ["/materials/corduroy/manifest.json"],
			btf: { meta: { width: 16, lights: 81, views: 81 } },
			trade: { url: "t", manifest: { model: { maxLobes: 4, lpcaComponents: 4 } }, tiers: {}, report: null },
			rows: rows.map((r) => ({ ...r, wallMs: [r.timeMs], gpuMs: [] })),
			results: { method: "gpu", device: { renderer: "SwiftShader" } },
			tool: null,
			gpu: { skipped: "no moderngl" },
			previews: { "raw BTF": "preview-raw-btf.png" },
			...extra,
		});

	it("writes bench.json's fields from a run, the raw samples last in each row", () => {
		const doc = run();
		expect(Object.keys(doc)).toEqual([
			"format",
			"version",
			"quick",
			"date",
			"seconds",
			"machine",
			"timing",
			"materials",
			"summary",
			"aims",
			"tool",
			"gpu",
			"previews",
			"rows",
		]);
		expect(doc).toMatchObject({ format: "spmm-bench", version: 1, quick: true, seconds: 90 });
		expect(doc.date).toBe("2026-01-01T00:01:30.000Z"); // when written, as a run's files are
		expect(doc.machine).toEqual({ cpus: 2, cpuModel: "cpu", renderer: "SwiftShader" });
		expect(doc.timing).toMatchObject({ method: "gpu", frames: 6, rounds: 3, warmup: 1, size: 128 });
		expect(doc.timing.note).toMatch(/^EXT_disjoint_timer_query_webgl2 .*drift-corrected/);
		expect(run({ results: { method: "wall", device: {} } }).timing.note).toMatch(/^wall time/);
		expect(doc.materials.trade).toEqual({
			url: "t",
			manifest: { maxLobes: 4, lpcaComponents: 4 },
			tiers: {},
			hasReport: false,
		});
		expect(doc.summary).toEqual(summarise(doc.rows, { unoptimisedLights: [2] }));
		expect(Object.keys(doc.rows[0]).slice(-2)).toEqual(["wallMs", "gpuMs"]);
	});

	it("takes the size aim from the tool study, else from the committed run", () => {
		const measured = { rows: [{ size: 64 }, { size: 256, pack: { bytes: 13e6, zstdBytes: 9e6 } }] };
		expect(sizeAim(measured)).toEqual({
			bytes: 13e6,
			figure: "13.00 MB (corduroy 256², full tier; zstd 9.00 MB)",
		});
		expect(sizeAim(null).bytes).toBeLessThanOrEqual(12.4e6);
		expect(run({ tool: measured }).aims.at(-1).met).toBe(false);
		expect(run().aims.at(-1).met).toBe(true);
	});

	it("names previews after their setting", () => {
		expect(previewFile("raw BTF")).toBe("preview-raw-btf.png");
		expect(previewFile("SPMM full")).toBe("preview-spmm-full.png");
	});

	it("records the run as one JUnit test case, failed when a row has no time", () => {
		const doc = run();
		const passed = junitReport(doc, 'out/"a"&b.json');
		expect(passed).toMatch(/<testsuite name="bench --quick" tests="1" failures="0"/);
		expect(passed).toContain('ran and wrote out/&quot;a&quot;&amp;b.json" time="90.0"></testcase>');
		doc.rows[3].timeMs = Number.NaN;
		const failed = junitReport(doc, "out.json");
		expect(failed).toMatch(/failures="1"/);
		expect(failed).toContain('<failure message="a row has no frame time"/>');
	});
});
