import { decode } from "fast-png";
import { describe, expect, it } from "vitest";
import { EXIT } from "../../scripts/render/exitCodes.js";
import { isJobsDocument, parseJobs } from "../../scripts/render/jobsFile.js";
import { outputFormat, screenshotOptions } from "../../scripts/render/outputFormat.js";
import { median } from "../../scripts/render/renderImages.js";
import { checkScreenshotOptions, dataUrlBytes, encodePng16, toRgba16 } from "../../src/viewer/encodeImage.js";

// The jobs format of npm run render's batch mode (issue 17; docs/render.md, "Batch rendering")
// and the encodings of Viewer.screenshot that need no browser.

const base = { source: "/j/jobs.json", baseDir: "/j", outDir: "/out" };

function refusal(input, options = base) {
	try {
		parseJobs(input, options);
	} catch (error) {
		return { code: error.code, message: error.message };
	}
	throw new Error("parseJobs accepted it");
}

describe("parseJobs", () => {
	it("merges the defaults into each job, resolves scenes and outputs, infers the format", () => {
		const jobs = parseJobs(
			{
				defaults: { scene: "scenes/a.json", width: 64, samples: 2, background: "#ffffff" },
				jobs: [
					{ out: "a.png" },
					{ out: "views/b.jpg", camera: { position: [0, 0, 1], target: [0, 0, 0], fovDeg: 30 } },
					{ out: "c.png", format: "png16", scene: "../other.json", quality: "fast", height: 48 },
					{ out: "d.webp", jpegQuality: 0.5, background: "transparent", exposure: 2 },
				],
			},
			base,
		);
		expect(jobs.map((j) => j.format)).toEqual(["png", "jpeg", "png16", "webp"]);
		expect(jobs[0]).toMatchObject({ index: 0, scene: "/j/scenes/a.json", out: "/out/a.png", name: "a.png" });
		expect(jobs[0]).toMatchObject({ width: 64, samples: 2, lighting: { background: "#ffffff" } });
		expect(jobs[1].out).toBe("/out/views/b.jpg");
		expect(jobs[1].camera.fovDeg).toBe(30);
		expect(jobs[2]).toMatchObject({ scene: "/other.json", quality: "fast", height: 48 });
		expect(jobs[3]).toMatchObject({ jpegQuality: 0.5, lighting: { background: "transparent", exposure: 2 } });
		expect(jobs[1].where).toBe("/j/jobs.json: jobs/1");
	});

	it("takes a bare list of jobs, and the command line's overrides win over every job", () => {
		const jobs = parseJobs([{ scene: "s.json", out: "a.png", width: 100, samples: 8 }], {
			...base,
			overrides: { width: 32, samples: undefined, lighting: { background: "transparent" } },
		});
		expect(jobs[0]).toMatchObject({ width: 32, samples: 8, lighting: { background: "transparent" } });
		const bytes = parseJobs([{ scene: "s.json", out: "a.png" }], { baseDir: "/j" });
		expect(bytes[0].out).toBeUndefined(); // no output folder: the results carry the bytes
	});

	it.each([
		[{ jobs: [] }, "field jobs: a list of at least one job"],
		[{ jobs: [{ out: "a.png" }] }, "field jobs/0/scene: missing"],
		[{ jobs: [{ scene: "s.json" }] }, "field jobs/0/out: missing"],
		[{ jobs: [{ scene: "s.json", out: "a.png", widht: 3 }] }, "field jobs/0/widht: not a field of a job"],
		[{ jobs: [{ scene: "s.json", out: "a.png" }], extra: 1 }, "field extra: not a field of a jobs document"],
		[{ defaults: { out: "a.png" }, jobs: [{ scene: "s" }] }, "field defaults/out: not a field"],
		[
			{
				jobs: [
					{ scene: "s", out: "a.png" },
					{ scene: "s", out: "b.png", width: 8 },
				],
			},
			"field jobs/1/width: 8:",
		],
		[
			{ jobs: [{ scene: "s", out: "a.png", samples: 0 }] },
			"field jobs/0/samples: 0: an integer from 1 to 4096",
		],
		[{ jobs: [{ scene: "s", out: "a.png", quality: "ultra" }] }, 'jobs/0/quality: "ultra": not a preset'],
		[{ jobs: [{ scene: "s", out: "a.png", format: "gif" }] }, 'jobs/0/format: "gif": not one of png, png16'],
		[
			{ jobs: [{ scene: "s", out: "a.png", format: "jpeg" }] },
			"jobs/0/format: jpeg does not fit the output a.png",
		],
		[
			{ jobs: [{ scene: "s", out: "a.jpg", background: "transparent" }] },
			"jobs/0/background: transparent, but jpeg",
		],
		[
			{ jobs: [{ scene: "s", out: "a.png", jpegQuality: 0.5 }] },
			"jobs/0/jpegQuality: only for jpeg and webp",
		],
		[{ jobs: [{ scene: "s", out: "a.jpg", jpegQuality: 2 }] }, "jobs/0/jpegQuality: 2: a number from 0 to 1"],
		[{ jobs: [{ scene: "s", out: "a.png", background: "red" }] }, 'jobs/0/background: "red": #rrggbb'],
		[{ jobs: [{ scene: "s", out: "a.png", camera: [0, 1] }] }, "jobs/0/camera: [0,1]: a camera"],
		[{ jobs: [{ scene: "s", out: "../a.png" }] }, "jobs/0/out: ../a.png leaves the output folder /out"],
		[{ jobs: [{ scene: "s", out: "x/../../a.png" }] }, "leaves the output folder"],
		[{ jobs: [{ scene: "s", out: "/tmp/a.png" }] }, "jobs/0/out: /tmp/a.png: write it relative"],
		[{ jobs: [{ scene: "s", out: "summary.json" }] }, "summary.json is the batch's own summary"],
		[
			{
				jobs: [
					{ scene: "s", out: "a.png" },
					{ scene: "t", out: "./a.png" },
				],
			},
			"jobs/1/out: ./a.png is also jobs/0/out",
		],
	])("refuses %j with exit 3, naming the job and the field", (input, message) => {
		const result = refusal(input);
		expect(result.code).toBe(EXIT.scene);
		expect(result.message).toContain(message);
		expect(result.message.startsWith("/j/jobs.json: ")).toBe(true);
	});

	it("tells a jobs document from a scene", () => {
		expect(isJobsDocument({ jobs: [] })).toBe(true);
		expect(isJobsDocument({ format: "spmm-scene", models: [] })).toBe(false);
		expect(isJobsDocument([])).toBe(false);
	});

	it("gives the median of the times", () => {
		expect(median([])).toBeNull();
		expect(median([3, 1, 2])).toBe(2);
		expect(median([4, 1, 2, 3])).toBe(2.5);
	});
});

describe("output formats", () => {
	it("takes the format from the extension unless given, and maps it to screenshot options", () => {
		expect(outputFormat("a.JPG", undefined)).toEqual({ format: "jpeg" });
		expect(outputFormat("a", undefined)).toEqual({ format: "png" });
		expect(outputFormat("a.png", "png16")).toEqual({ format: "png16" });
		expect(outputFormat("a.webp", "png").error).toContain("does not fit");
		expect(screenshotOptions("png16")).toEqual({ mimeType: "image/png", bitDepth: 16 });
		expect(screenshotOptions("jpeg", 0.7)).toEqual({ mimeType: "image/jpeg", bitDepth: 8, quality: 0.7 });
		expect(screenshotOptions("png", 0.7)).toEqual({ mimeType: "image/png", bitDepth: 8 });
	});
});

describe("screenshot encodings", () => {
	const ok = { mimeType: "image/png", quality: undefined, bitDepth: 8, transparent: false };
	it.each([
		[{ mimeType: "image/gif" }, 'mimeType "image/gif" is not one of image/png, image/jpeg, image/webp'],
		[{ quality: 1.5 }, "quality 1.5 is not a number from 0 to 1"],
		[{ bitDepth: 12 }, "bitDepth 12 is not 8 or 16"],
		[{ bitDepth: 16, mimeType: "image/webp" }, "bitDepth 16 needs mimeType image/png"],
		[{ transparent: "yes" }, 'transparent "yes" is not true or false'],
		[{ transparent: true, mimeType: "image/jpeg" }, "transparent: image/jpeg has no alpha channel"],
	])("refuses %j, naming the field", (change, message) => {
		expect(() => checkScreenshotOptions({ ...ok, ...change })).toThrow(`screenshot: ${message}`);
	});

	it("reads data URLs, refusing one of another type than asked", () => {
		expect([...dataUrlBytes(`data:image/png;base64,${btoa("\x89PNG")}`, "image/png")]).toEqual([
			137, 80, 78, 71,
		]);
		expect(() => dataUrlBytes("data:image/png;base64,AAAA", "image/webp")).toThrow(
			"cannot encode image/webp (it gave image/png)",
		);
	});

	it("writes a 16-bit RGBA PNG, rows flipped, colour un-premultiplied for transparency", async () => {
		// 2 × 2, rows from the bottom as GL reads them: bottom row red at half coverage, black.
		const data = Float32Array.from([0.5, 0, 0, 0.5, 0, 0, 0, 0, 0.25, 0.5, 1, 1, 2, -1, 0.5, 1]);
		const straight = toRgba16(data, 2, 2, { premultiplied: true });
		const png = decode(await encodePng16(2, 2, straight));
		expect([png.width, png.height, png.depth, png.channels]).toEqual([2, 2, 16, 4]);
		expect([...png.data]).toEqual([
			...[16384, 32768, 65535, 65535, 65535, 0, 32768, 65535], // the top row (GL's last)
			...[65535, 0, 0, 32768, 0, 0, 0, 0], // 0.5 premultiplied by 0.5: full red, half alpha
		]);
	});
});
