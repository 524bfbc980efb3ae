import { existsSync, realpathSync, statSync } from "node:fs";
import { dirname, resolve } from "node:path";
import { isInside } from "./confinePath.js";
import { EXIT, fail, RenderError } from "./exitCodes.js";
import { interrupted } from "./interrupts.js";
import { isJobsDocument } from "./jobsFile.js";
import { outputFormat, screenshotOptions, transparent } from "./outputFormat.js";
import { prepareJob } from "./prepareJob.js";
import { readJsonFile, validateSceneDocument } from "./readScene.js";
import { parseRenderArgs, usage } from "./renderArgs.js";
import { renderImages } from "./renderImages.js";
import { openSession } from "./renderSession.js";
import { withoutFileText } from "./withoutFileText.js";
import { checkOutput, writeAtomically } from "./writePng.js";

const seconds = (ms) => `${(ms / 1000).toFixed(1)} s`;

/**
 * The folder served and the scene's folder, both real paths: --root, which must be a folder that
 * holds the scene file, else the scene file's own folder. Throws RenderError(2).
 */
export function renderRoot(scenePath, rootOption) {
	const sceneFolder = realpathSync(dirname(scenePath));
	if (rootOption === undefined) return { root: sceneFolder, sceneFolder };
	let root;
	try {
		root = realpathSync(rootOption);
		if (!statSync(root).isDirectory()) throw Object.assign(new Error(), { code: "ENOTDIR" });
	} catch (error) {
		fail(EXIT.usage, `--root ${rootOption}: not a folder (${error.code ?? error.message})`);
	}
	if (!isInside(root, sceneFolder)) {
		fail(EXIT.usage, `--root ${rootOption}: does not hold the scene file ${scenePath}`);
	}
	return { root, sceneFolder };
}

/**
 * Renders a scene file to an image, or a jobs file to a folder of images (docs/render.md);
 * returns the exit code (messages on `stderr`, prefixed "render:"). `cwd` is where relative
 * paths of the command line start.
 */
export async function main(
	argv = process.argv.slice(2),
	{ cwd = process.cwd(), stderr = process.stderr } = {},
) {
	const say = (text) => stderr.write(`render: ${text}\n`);
	const started = Date.now();
	let options;
	try {
		options = parseRenderArgs(argv);
	} catch (error) {
		say(error.message);
		stderr.write("Run with --help for usage.\n");
		return error.code ?? EXIT.usage;
	}
	if (options.help) {
		process.stdout.write(`${usage()}\n`);
		return EXIT.ok;
	}
	const log = options.verbose ? say : () => {};
	const summary = options.quiet ? () => {} : say;
	const inputPath = resolve(cwd, options.scene);
	const out = resolve(cwd, options.out);
	let session;
	try {
		const input = await readJsonFile(inputPath);
		if (isJobsDocument(input))
			return await batch(input, { ...options, inputPath, out, cwd, say, log, summary });
		const document = await validateSceneDocument(input, inputPath);
		const { root } = renderRoot(inputPath, options.root && resolve(cwd, options.root));
		const format = outputFormat(out, options.format);
		if (format.error) fail(EXIT.usage, `--format ${format.error}`);
		const job = {
			scene: inputPath,
			width: options.width,
			height: options.height,
			samples: options.samples,
			quality: options.quality,
			lighting: options.lighting ?? {},
			format: format.format,
		};
		const prepared = await prepareJob(job, {
			root,
			cache: new Map([[inputPath, Promise.resolve(document)]]),
		});
		await checkOutput(out);
		const deadline = started + options.timeoutMs;
		session = await openSession({ dist: options.dist, root, deadline, log });
		const result = await session.render({
			...prepared,
			screenshot: {
				...screenshotOptions(format.format, options.jpegQuality),
				transparent: transparent(prepared),
			},
			deadline,
			timeoutMs: options.timeoutMs,
		});
		const { width, height, samples } = prepared;
		log(
			`rendered on ${result.renderer}: loads ${seconds(result.loadMs)}, ${samples} sample(s) in ${seconds(result.frameMs)}`,
		);
		await writeAtomically(out, result.bytes);
		summary(
			`wrote ${out} (${width}×${height}, ${samples} sample(s), ${result.bytes.length} bytes) in ${seconds(Date.now() - started)}`,
		);
		return EXIT.ok;
	} catch (error) {
		if (interrupted()) return EXIT.bug; // the signal's handler exits with its own code
		if (!(error instanceof RenderError)) {
			say(`unexpected error: ${withoutFileText(error.stack ?? error.message)}`);
			return EXIT.bug;
		}
		say(error.message);
		return error.code;
	} finally {
		await session?.close().catch(() => {});
	}
}

/**
 * npm run render -- JOBS.json OUT_DIR/: every job into OUT_DIR (made when missing) with
 * renderImages, the scenes' paths relative to the jobs file, served from --root or the jobs
 * file's folder. One summary line (unless --quiet), a line per job with --verbose, one per failed
 * job always. Returns the batch's exit code; throws RenderError for what stops it as a whole.
 */
async function batch(document, { inputPath, out, cwd, say, log, summary, ...options }) {
	if (existsSync(out) && !statSync(out).isDirectory()) {
		fail(EXIT.output, `${out}: not a folder; a jobs file renders into a folder`);
	}
	const overrides = {
		width: options.width,
		height: options.height,
		samples: options.samples,
		quality: options.quality,
		format: options.format,
		jpegQuality: options.jpegQuality,
		lighting: options.lighting,
	};
	const result = await renderImages(document, {
		baseDir: dirname(inputPath),
		root: options.root === undefined ? dirname(inputPath) : resolve(cwd, options.root),
		dist: options.dist,
		outDir: out,
		timeoutMs: options.timeoutMs,
		overrides,
		source: inputPath,
		log,
		onProgress: (job, { done, total }) => {
			if (job.exitCode !== EXIT.ok) say(`job ${job.index} (${job.out}): ${job.error}`);
			else
				log(
					`[${done}/${total}] ${job.out} (${job.width}×${job.height}, ${job.samples} sample(s)) in ${seconds(job.ms)}`,
				);
		},
	});
	const median =
		result.medianMsAfterFirst === null
			? ""
			: ` (median ${seconds(result.medianMsAfterFirst)}/image after the first)`;
	summary(
		`${result.images} image(s) in ${seconds(result.totalMs)}${median}, ${result.failed} failed -> ${resolve(out, "summary.json")}`,
	);
	return result.exitCode;
}
