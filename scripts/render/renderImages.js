import { mkdirSync, realpathSync, statSync } from "node:fs";
import { access, constants } from "node:fs/promises";
import { dirname, join, resolve } from "node:path";
import { EXIT, fail, RenderError } from "./exitCodes.js";
import { interrupted } from "./interrupts.js";
import { parseJobs } from "./jobsFile.js";
import { screenshotOptions, transparent } from "./outputFormat.js";
import { prepareJob } from "./prepareJob.js";
import { DEFAULT_TIMEOUT_S } from "./renderArgs.js";
import { openSession } from "./renderSession.js";
import { withoutFileText } from "./withoutFileText.js";
import { writeAtomically } from "./writePng.js";

// renderImages (issue 17, "Batch rendering"; docs/render.md): many renders with one server, one
// Chromium and one page, for CI scripts and for `npm run render -- jobs.json OUT_DIR/`.

/** The median of a list of numbers (null for none). */
export function median(values) {
	if (!values.length) return null;
	const sorted = [...values].sort((a, b) => a - b);
	const mid = sorted.length >> 1;
	return sorted.length % 2 ? sorted[mid] : (sorted[mid - 1] + sorted[mid]) / 2;
}

/** The folder served: `root`, which must be a folder, as a real path. Throws RenderError(2). */
function realRoot(root) {
	try {
		const real = realpathSync(root);
		if (!statSync(real).isDirectory()) throw Object.assign(new Error(), { code: "ENOTDIR" });
		return real;
	} catch (error) {
		fail(EXIT.usage, `--root ${root}: not a folder (${error.code ?? error.message})`);
	}
}

/** Makes the output folder (and its parents) when missing; throws RenderError(6). */
async function makeOutDir(outDir) {
	try {
		mkdirSync(outDir, { recursive: true });
		if (!statSync(outDir).isDirectory()) throw Object.assign(new Error(), { code: "ENOTDIR" });
		await access(outDir, constants.W_OK);
	} catch (error) {
		fail(EXIT.output, `${outDir}: cannot write into this folder (${error.code ?? error.message})`);
	}
}

/** A failed job's entry: exit code and message of `error` (a RenderError, else a bug: 1). */
function failure(error) {
	if (error instanceof RenderError) return { exitCode: error.code, error: error.message };
	return { exitCode: EXIT.bug, error: `unexpected error: ${withoutFileText(error.stack ?? error.message)}` };
}

/**
 * Renders a batch of jobs (scripts/render/jobsFile.js's format: {defaults?, jobs}, or the list of
 * jobs). Every job is checked, and its scene read and checked, before the browser starts; a
 * job that fails there or in the browser is reported and the others go on.
 *
 * @param {object | object[]} jobs - the parsed jobs document, or its list of jobs
 * @param {object} [options]
 * @param {string} [options.baseDir] - where the jobs' scene paths start (default: the working folder)
 * @param {string} [options.root] - the folder served; it must hold every scene (default: baseDir)
 * @param {boolean} [options.dist] - serve the built app in dist/ instead of the sources
 * @param {string} [options.outDir] - write each image there (atomically) and summary.json;
 *   without it the results carry the bytes
 * @param {(result: object, progress: {done: number, total: number}) => void} [options.onProgress]
 *   - after each job, with its result
 * @param {number} [options.timeoutMs] - per job, and for the start of the browser (default 120 s)
 * @param {object} [options.overrides] - fields that win over every job's (the command line's)
 * @param {string} [options.source] - the jobs file, for messages
 * @param {(text: string) => void} [options.log] - the step-by-step lines (default: none)
 * @param {boolean} [options.freshPage] - a new page for every job, reusing nothing (slower; for
 *   checking that reuse changes no byte)
 * @returns {Promise<{images: number, failed: number, totalMs: number,
 *   medianMsAfterFirst: number | null, exitCode: number, jobs: {index: number, out: string,
 *   exitCode: number, error?: string, ms: number, bytes?: Buffer}[]}>} exitCode: 0 when every
 *   job passed, else the highest exit code of a failed job. Throws RenderError for what stops
 *   the whole batch before any job runs: a jobs document that is not valid (3), a root that is
 *   not a folder (2), an output folder that cannot be written (6).
 */
export async function renderImages(jobs, options = {}) {
	const started = Date.now();
	const {
		baseDir = process.cwd(),
		dist = false,
		onProgress = () => {},
		timeoutMs = DEFAULT_TIMEOUT_S * 1000,
		overrides = {},
		source = "jobs",
		log = () => {},
		freshPage = false,
	} = options;
	const root = realRoot(options.root ?? baseDir);
	const outDir = options.outDir === undefined ? undefined : resolve(options.outDir);
	const parsed = parseJobs(jobs, { source, baseDir: resolve(baseDir), outDir, overrides });
	if (outDir !== undefined) await makeOutDir(outDir);

	const results = [];
	const ready = [];
	const cache = new Map(); // scene file → its validated document
	for (const job of parsed) {
		const t0 = Date.now();
		try {
			ready.push({ job, prepared: await prepareJob(job, { root, cache }) });
		} catch (error) {
			results[job.index] = { index: job.index, out: job.name, ...failure(error), ms: Date.now() - t0 };
		}
	}
	let done = 0;
	for (const result of results.filter(Boolean)) onProgress(result, { done: ++done, total: parsed.length });

	let session = null;
	try {
		if (ready.length) {
			try {
				session = await openSession({ dist, root, deadline: Date.now() + timeoutMs, log, freshPage });
			} catch (error) {
				if (interrupted()) throw error;
				for (const { job } of ready)
					results[job.index] = { index: job.index, out: job.name, ...failure(error), ms: 0 };
				ready.length = 0;
			}
		}
		for (const { job, prepared } of ready) {
			const t0 = Date.now();
			let result;
			try {
				const image = await session.render({
					...prepared,
					screenshot: {
						...screenshotOptions(job.format, job.jpegQuality),
						transparent: transparent(prepared),
					},
					deadline: t0 + timeoutMs,
					timeoutMs,
				});
				if (job.out !== undefined) {
					mkdirSync(dirname(job.out), { recursive: true });
					await writeAtomically(job.out, image.bytes);
				}
				result = {
					index: job.index,
					out: job.name,
					exitCode: EXIT.ok,
					ms: Date.now() - t0,
					width: prepared.width,
					height: prepared.height,
					samples: prepared.samples,
					format: job.format,
					size: image.bytes.length,
					loadMs: Math.round(image.loadMs),
					frameMs: Math.round(image.frameMs),
					...(job.out === undefined ? { bytes: image.bytes } : {}),
				};
			} catch (error) {
				if (interrupted()) throw error;
				result = { index: job.index, out: job.name, ...failure(error), ms: Date.now() - t0 };
			}
			results[job.index] = result;
			onProgress(result, { done: ++done, total: parsed.length });
		}
	} finally {
		await session?.close();
	}

	const rendered = ready.map(({ job }) => results[job.index]);
	const passed = results.filter((r) => r.exitCode === EXIT.ok);
	const summary = {
		images: passed.length,
		failed: results.length - passed.length,
		totalMs: Date.now() - started,
		medianMsAfterFirst: median(
			rendered
				.slice(1)
				.filter((r) => r.exitCode === EXIT.ok)
				.map((r) => r.ms),
		),
		exitCode: Math.max(EXIT.ok, ...results.map((r) => r.exitCode)),
		jobs: results,
	};
	if (outDir !== undefined) {
		const file = { ...summary, jobs: results.map(({ bytes, ...rest }) => rest) };
		await writeAtomically(join(outDir, "summary.json"), `${JSON.stringify(file, null, "\t")}\n`);
	}
	return summary;
}
