import { basename, join, relative, sep } from "node:path";
import { decodeFully } from "./confinePath.js";
import { EXIT, fail, RenderError } from "./exitCodes.js";
import { requestVerdict } from "./requestVerdict.js";
import { withoutFileText } from "./withoutFileText.js";

const seconds = (ms) => `${(ms / 1000).toFixed(1)} s`;

/** Resolves with `promise`, or calls `onTimeout` (which throws) at `deadline` (Date.now() units). */
function withDeadline(promise, deadline, onTimeout) {
	let timer;
	const expired = new Promise((_, reject) => {
		timer = setTimeout(
			() => {
				try {
					onTimeout();
				} catch (error) {
					reject(error);
				}
			},
			Math.max(0, deadline - Date.now()),
		);
	});
	return Promise.race([promise, expired]).finally(() => clearTimeout(timer));
}

/**
 * Served URLs back to files, for messages (the prefix is random and means nothing to a reader),
 * and the excerpts of file text that JSON errors quote taken out.
 */
function messageMaker(origin, prefix, root) {
	const served = new RegExp(
		`(?:${origin.replace(/[.*+?^${}()|[\]\\]/g, "\\$&")})?${prefix}/([^\\s"'():]*)`,
		"g",
	);
	return (text) => withoutFileText(text).replace(served, (_, rest) => join(root, decodeFully(rest) ?? rest));
}

/**
 * Renders the scene on render.html (src/render/main.js) and returns the PNG's bytes. Every
 * request the page makes passes requestVerdict first; a refused one fails the render (exit 4)
 * even when the page would have drawn without it (three's GLTFLoader draws a model whose
 * texture failed). Throws RenderError with the exit code of what went wrong.
 * @param {object} job - browser, server ({url}), prefix, root (real path), scenePath,
 *   sceneFolder (real path), document, assets (sceneAssets()), width, height, samples, deadline,
 *   timeoutMs, log
 * @returns {Promise<{png: Buffer, renderer: string, loadMs: number, frameMs: number}>}
 */
export async function renderPage(job) {
	const { browser, server, prefix, root, scenePath, sceneFolder, document, assets, log } = job;
	const origin = new URL(server.url).origin;
	const onDisk = messageMaker(origin, prefix, root);
	const sceneFile = relative(root, join(sceneFolder, basename(scenePath)));
	const sceneUrl = `${origin}${prefix}/${sceneFile.split(sep).map(encodeURIComponent).join("/")}`;
	const byUrl = new Map();
	for (const asset of assets) {
		try {
			byUrl.set(new URL(asset.url, sceneUrl).href, asset);
		} catch {
			// Not a URL the page can resolve either: its load fails and says so.
		}
	}

	const page = await browser.newPage();
	await page.setViewport({ width: 800, height: 600, deviceScaleFactor: 1 });
	const refused = []; // requests outside the root or off the server: each fails the render
	const failed = []; // requests that failed otherwise, for the message of exit 4
	const pending = new Set(); // the scene's models and materials being loaded (the page says)
	await page.exposeFunction("spmmReport", ({ type, url }) => {
		if (type === "start") pending.add(url);
		else pending.delete(url);
		if (type === "done") log(`loaded ${onDisk(url)}`);
	});
	await page.setRequestInterception(true);
	page.on("request", (request) => {
		const verdict = requestVerdict(
			{ url: request.url(), resourceType: request.resourceType() },
			{ origin, prefix, root },
		);
		if (verdict.allow) return request.continue();
		refused.push(verdict.refused);
		request.abort("blockedbyclient");
	});
	page.on("response", (response) => {
		const request = response.request();
		if (response.status() >= 400) failed.push(`${response.url()}: HTTP ${response.status()}`);
		else if (request.method() === "GET" && response.url().includes(prefix)) {
			log(`fetching ${onDisk(response.url())} (${response.headers()["content-length"] ?? "?"} bytes)`);
		}
	});
	page.on("requestfailed", (request) => {
		// Loads still running when another one failed are aborted as the browser closes: not news.
		const reason = request.failure()?.errorText ?? "failed";
		if (reason !== "net::ERR_ABORTED" && reason !== "net::ERR_BLOCKED_BY_CLIENT")
			failed.push(`${request.url()}: ${reason}`);
	});
	const problems = []; // what the page said went wrong, for the messages of exit 5
	page.on("console", (message) => {
		const type = message.type();
		if (type !== "error" && type !== "warn") return;
		if (type === "error") problems.push(onDisk(message.text()));
		log(`page console.${type}: ${onDisk(message.text())}`);
	});
	page.on("pageerror", (error) => {
		problems.push(onDisk(error.message));
		log(`page error: ${onDisk(error.message)}`);
	});
	const reported = () => (problems.length ? `; the page reported: ${problems.join("; ")}` : "");
	const refusals = () => fail(EXIT.asset, `${scenePath}: ${refused.join("; ")}`);
	const stalled = (doing) => () => {
		if (refused.length) refusals();
		const after = `timed out after ${seconds(job.timeoutMs)}`;
		const waiting = [...pending].map(onDisk);
		if (waiting.length) fail(EXIT.asset, `${after}; still loading ${waiting.join(", ")}`);
		fail(EXIT.browser, `${after} ${doing}${reported()}`);
	};

	try {
		const opened = page.goto(new URL("render.html", server.url).href, { waitUntil: "load", timeout: 0 });
		await withDeadline(opened, job.deadline, stalled("opening render.html"));
	} catch (error) {
		if (error instanceof RenderError) throw error;
		fail(EXIT.browser, `render.html did not open: ${onDisk(error.message)}`);
	}
	// Module scripts run before the load event: no function now means its imports failed.
	if (!(await page.evaluate(() => typeof window.spmmRender === "function"))) {
		fail(EXIT.browser, `render.html did not start${reported()}`);
	}
	const count = (kind) => assets.filter((a) => a.field.startsWith(kind)).length;
	log(`loading ${scenePath}: ${count("models")} model(s), ${count("materials")} material(s)`);
	let result;
	try {
		result = await withDeadline(
			page.evaluate((j) => window.spmmRender(j), {
				scene: document,
				baseUrl: sceneUrl,
				where: scenePath,
				width: job.width,
				height: job.height,
				samples: job.samples,
			}),
			job.deadline,
			stalled("rendering"),
		);
	} catch (error) {
		if (error instanceof RenderError) throw error;
		fail(EXIT.browser, `the render page failed: ${onDisk(error.message)}${reported()}`);
	}
	if (refused.length) refusals();
	if (!result.ok) {
		if (result.kind === "webgl") fail(EXIT.browser, onDisk(result.message));
		if (result.kind === "scene") fail(EXIT.scene, onDisk(result.message));
		const asset = byUrl.get(result.url);
		const what = asset ? `field ${asset.field}: ${asset.url}` : onDisk(result.url ?? "an asset");
		const requests = failed.length ? `; failed requests: ${failed.map(onDisk).join(", ")}` : "";
		fail(EXIT.asset, `${scenePath}: ${what}: ${onDisk(result.message)}${requests}`);
	}
	const { png, ...rest } = result;
	return { ...rest, png: Buffer.from(png, "base64") };
}
