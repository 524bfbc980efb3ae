import { randomBytes } from "node:crypto";
import { realpathSync, statSync } from "node:fs";
import { dirname, resolve } from "node:path";
import { applyLighting } from "./applyLighting.js";
import { isInside } from "./confinePath.js";
import { EXIT, fail, RenderError } from "./exitCodes.js";
import { interrupted, keepingSignals } from "./interrupts.js";
import { readScene } from "./readScene.js";
import { DEFAULT_SIZE, parseRenderArgs, SAMPLING, usage } from "./renderArgs.js";
import { renderPage } from "./renderPage.js";
import { sceneAssets } from "./sceneAssets.js";
import { startChromium } from "./startChromium.js";
import { startServer } from "./startServer.js";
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
 * Renders a scene file to a PNG; returns the exit code (messages on `stderr`, prefixed
 * "render:"). `cwd` is where relative paths of the command line start.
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
	const log = options.quiet ? () => {} : say;
	const scenePath = resolve(cwd, options.scene);
	const out = resolve(cwd, options.out);
	const deadline = started + options.timeoutMs;
	let server;
	let chromium;
	try {
		const document = applyLighting(await readScene(scenePath), options.lighting ?? {});
		const { root, sceneFolder } = renderRoot(scenePath, options.root && resolve(cwd, options.root));
		const assets = sceneAssets(document, scenePath, root);
		await checkOutput(out);
		const width = options.width ?? document.canvas?.width ?? DEFAULT_SIZE.width;
		const height = options.height ?? document.canvas?.height ?? DEFAULT_SIZE.height;
		if (options.quality) document.quality = options.quality;
		const samples = options.samples ?? document.samples ?? SAMPLING.defaultSamples;

		// A random prefix: no other program on the host can guess its way into the root folder.
		const prefix = `/__scene__/${randomBytes(16).toString("hex")}`;
		const [serverResult, browserResult] = await Promise.allSettled([
			keepingSignals(() => startServer({ dist: options.dist, prefix, root })),
			startChromium({ timeoutMs: Math.max(1000, deadline - Date.now()) }),
		]);
		if (serverResult.status === "fulfilled") server = serverResult.value;
		if (browserResult.status === "fulfilled") chromium = browserResult.value;
		if (serverResult.status === "rejected") {
			const error = serverResult.reason;
			if (error instanceof RenderError) throw error;
			fail(EXIT.browser, `Vite could not start: ${error.message}`);
		}
		if (browserResult.status === "rejected") {
			fail(EXIT.browser, `Chromium could not start: ${browserResult.reason.message}`);
		}
		log(
			`serving ${options.dist ? "dist/" : "the repository"} at ${new URL(server.url).origin}, the root ${root}`,
		);
		const result = await renderPage({
			browser: chromium.browser,
			server,
			prefix,
			root,
			scenePath,
			sceneFolder,
			document,
			assets,
			width,
			height,
			samples,
			deadline,
			timeoutMs: options.timeoutMs,
			log,
		});
		log(
			`rendered on ${result.renderer}: loads ${seconds(result.loadMs)}, ${samples} sample(s) in ${seconds(result.frameMs)}`,
		);
		await writeAtomically(out, result.png);
		log(
			`wrote ${out} (${width}×${height}, ${samples} sample(s), ${result.png.length} bytes) in ${seconds(Date.now() - started)}`,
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
		await chromium?.close().catch(() => {});
		await server?.close().catch(() => {});
	}
}
