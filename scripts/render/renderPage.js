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
 * Opens render.html (src/render/main.js) on `browser`, ready to render one job after another with
 * one viewer, which keeps the models' bytes and the materials that the next job names again
 * (issue 17, "Batch rendering"). Every request the page makes passes requestVerdict first; a
 * refused one fails the job it belongs to (exit 4) even when the page would have drawn without
 * it (three's GLTFLoader draws a model whose texture failed). `broken` says the page cannot go
 * on (it crashed, lost its WebGL context or a job timed out in it): open another.
 * Throws RenderError(5) when the page does not open by `deadline` (Date.now() units).
 * @param {object} options - browser, server ({url}), prefix, root (real path), deadline,
 *   timeoutMs, log
 * @returns {Promise<{render: (job: object) => Promise<object>, close: () => Promise<void>,
 *   broken: boolean}>}
 */
export async function openPage({ browser, server, prefix, root, deadline, timeoutMs, log }) {
	const origin = new URL(server.url).origin;
	const onDisk = messageMaker(origin, prefix, root);
	const fresh = () => ({ refused: [], failed: [], pending: new Set(), problems: [] });
	let state = fresh(); // of the job being rendered
	let broken = false;
	let onCrash = () => {};

	const page = await browser.newPage();
	await page.setViewport({ width: 800, height: 600, deviceScaleFactor: 1 });
	page.on("error", (error) => {
		// The page's renderer process died ("Page crashed!"): nothing more comes from this page.
		broken = true;
		onCrash(error);
	});
	await page.exposeFunction("spmmReport", ({ type, url }) => {
		if (type === "start") state.pending.add(url);
		else state.pending.delete(url);
		if (type === "done") log(`loaded ${onDisk(url)}`);
	});
	await page.setRequestInterception(true);
	page.on("request", (request) => {
		const verdict = requestVerdict(
			{ url: request.url(), resourceType: request.resourceType() },
			{ origin, prefix, root },
		);
		if (verdict.allow) return request.continue();
		state.refused.push(verdict.refused);
		request.abort("blockedbyclient");
	});
	page.on("response", (response) => {
		const request = response.request();
		if (response.status() >= 400) state.failed.push(`${response.url()}: HTTP ${response.status()}`);
		else if (request.method() === "GET" && response.url().includes(prefix)) {
			log(`fetching ${onDisk(response.url())} (${response.headers()["content-length"] ?? "?"} bytes)`);
		}
	});
	page.on("requestfailed", (request) => {
		// Loads still running when another one failed are aborted as the browser closes: not news.
		const reason = request.failure()?.errorText ?? "failed";
		if (reason !== "net::ERR_ABORTED" && reason !== "net::ERR_BLOCKED_BY_CLIENT")
			state.failed.push(`${request.url()}: ${reason}`);
	});
	page.on("console", (message) => {
		const type = message.type();
		if (type !== "error" && type !== "warn") return;
		if (type === "error") state.problems.push(onDisk(message.text()));
		log(`page console.${type}: ${onDisk(message.text())}`);
	});
	page.on("pageerror", (error) => {
		state.problems.push(onDisk(error.message));
		log(`page error: ${onDisk(error.message)}`);
	});
	const reported = () => (state.problems.length ? `; the page reported: ${state.problems.join("; ")}` : "");

	/** Runs `promise` until `until`; a timeout or a crash marks the page broken and throws. */
	const guarded = (promise, until, onTimeout) => {
		const crashed = new Promise((_, reject) => {
			onCrash = (error) =>
				reject(new RenderError(EXIT.browser, `the render page crashed (${error.message})${reported()}`));
		});
		return withDeadline(Promise.race([promise, crashed]), until, () => {
			broken = true; // the page is still busy with it
			onTimeout();
		}).finally(() => {
			onCrash = () => {};
		});
	};

	try {
		const opened = page.goto(new URL("render.html", server.url).href, { waitUntil: "load", timeout: 0 });
		await guarded(opened, deadline, () =>
			fail(EXIT.browser, `timed out after ${seconds(timeoutMs)} opening render.html${reported()}`),
		);
	} catch (error) {
		await page.close().catch(() => {});
		if (error instanceof RenderError) throw error;
		fail(EXIT.browser, `render.html did not open: ${onDisk(error.message)}`);
	}
	// Module scripts run before the load event: no function now means its imports failed.
	if (!(await page.evaluate(() => typeof window.spmmRender === "function"))) {
		await page.close().catch(() => {});
		fail(EXIT.browser, `render.html did not start${reported()}`);
	}

	/**
	 * Renders one job and returns the image's bytes. Throws RenderError with the exit code of
	 * what went wrong.
	 * @param {object} job - scenePath, sceneFolder (real path), document, assets (sceneAssets()),
	 *   width, height, samples, screenshot (Viewer.screenshot's options: mimeType, bitDepth,
	 *   quality?), deadline, timeoutMs
	 * @returns {Promise<{bytes: Buffer, renderer: string, loadMs: number, frameMs: number}>}
	 */
	async function render(job) {
		const { scenePath, sceneFolder, document, assets } = job;
		state = fresh();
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
		const refusals = () => fail(EXIT.asset, `${scenePath}: ${state.refused.join("; ")}`);
		const stalled = (doing) => () => {
			if (state.refused.length) refusals();
			const after = `timed out after ${seconds(job.timeoutMs)}`;
			const waiting = [...state.pending].map(onDisk);
			if (waiting.length) fail(EXIT.asset, `${after}; still loading ${waiting.join(", ")}`);
			fail(EXIT.browser, `${after} ${doing}${reported()}`);
		};
		const count = (kind) => assets.filter((a) => a.field.startsWith(kind)).length;
		log(`loading ${scenePath}: ${count("models")} model(s), ${count("materials")} material(s)`);
		let result;
		try {
			result = await guarded(
				page.evaluate((j) => window.spmmRender(j), {
					scene: document,
					baseUrl: sceneUrl,
					where: scenePath,
					width: job.width,
					height: job.height,
					samples: job.samples,
					screenshot: job.screenshot ?? {},
				}),
				job.deadline,
				stalled("rendering"),
			);
		} catch (error) {
			if (error instanceof RenderError) throw error;
			broken = true;
			fail(EXIT.browser, `the render page failed: ${onDisk(error.message)}${reported()}`);
		}
		if (state.refused.length) refusals();
		if (!result.ok) {
			if (result.kind === "webgl") {
				broken = true; // a lost context or a failed start: the next job gets a new page
				fail(EXIT.browser, onDisk(result.message));
			}
			if (result.kind === "scene") fail(EXIT.scene, onDisk(result.message));
			const asset = byUrl.get(result.url);
			const what = asset ? `field ${asset.field}: ${asset.url}` : onDisk(result.url ?? "an asset");
			const requests = state.failed.length ? `; failed requests: ${state.failed.map(onDisk).join(", ")}` : "";
			fail(EXIT.asset, `${scenePath}: ${what}: ${onDisk(result.message)}${requests}`);
		}
		if (typeof result.image !== "string") {
			// A dist/ built before issue 17's page (it answered {png}): its pages ignore the formats.
			fail(
				EXIT.browser,
				"the render page gave no image: dist/ is older than scripts/render; run npm run build",
			);
		}
		const { image, ...rest } = result;
		return { ...rest, bytes: Buffer.from(image, "base64") };
	}

	return {
		render,
		close: () => page.close().catch(() => {}),
		get broken() {
			return broken || page.isClosed();
		},
	};
}
