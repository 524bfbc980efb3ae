import { randomBytes } from "node:crypto";
import { EXIT, fail, RenderError } from "./exitCodes.js";
import { keepingSignals } from "./interrupts.js";
import { openPage } from "./renderPage.js";
import { startChromium } from "./startChromium.js";
import { startServer } from "./startServer.js";

/**
 * One server (Vite: the sources, or dist/ with `dist`) serving `root` under a random prefix, one
 * Chromium and one render page, for any number of jobs (issue 17, "Batch rendering"). A page that
 * broke (it crashed, lost its WebGL context, or a job timed out in it) is replaced by a new one
 * for the next job, and a browser that went away by a new browser. Throws RenderError(5) when the
 * server or Chromium does not start by `deadline`, RenderError(2) for --dist without a build.
 * With `freshPage` every job gets a new page (nothing loaded or compiled is reused: a single
 * render's conditions without a browser start each; tests/e2e/renderBatch.test.js compares).
 * @param {{dist: boolean, root: string, deadline: number, log: (text: string) => void,
 *   freshPage?: boolean}} options
 * @returns {Promise<{render: (job: object) => Promise<object>, close: () => Promise<void>}>}
 */
export async function openSession({ dist, root, deadline, log, freshPage = false }) {
	// A random prefix: no other program on the host can guess its way into the root folder.
	const prefix = `/__scene__/${randomBytes(16).toString("hex")}`;
	const launch = (until) => startChromium({ timeoutMs: Math.max(1000, until - Date.now()) });
	const [serverResult, browserResult] = await Promise.allSettled([
		keepingSignals(() => startServer({ dist, prefix, root })),
		launch(deadline),
	]);
	const server = serverResult.status === "fulfilled" ? serverResult.value : null;
	let chromium = browserResult.status === "fulfilled" ? browserResult.value : null;
	if (!server || !chromium) {
		await chromium?.close().catch(() => {});
		await server?.close().catch(() => {});
		if (!server) {
			const error = serverResult.reason;
			if (error instanceof RenderError) throw error;
			fail(EXIT.browser, `Vite could not start: ${error.message}`);
		}
		fail(EXIT.browser, `Chromium could not start: ${browserResult.reason.message}`);
	}
	log(`serving ${dist ? "dist/" : "the repository"} at ${new URL(server.url).origin}, the root ${root}`);
	let page = null;

	/** Renders one job (renderPage.js's render) on the page, opening one first when needed. */
	async function render(job) {
		if (page?.broken || (page && freshPage)) {
			if (page.broken) log("the render page broke; opening another");
			await page.close();
			page = null;
		}
		if (!chromium.browser.connected) {
			log("Chromium went away; starting another");
			await chromium.close().catch(() => {});
			try {
				chromium = await launch(job.deadline);
			} catch (error) {
				fail(EXIT.browser, `Chromium could not start: ${error.message}`);
			}
		}
		page ??= await openPage({
			browser: chromium.browser,
			server,
			prefix,
			root,
			deadline: job.deadline,
			timeoutMs: job.timeoutMs,
			log,
		});
		return page.render(job);
	}

	return {
		render,
		close: async () => {
			await page?.close();
			await chromium.close().catch(() => {});
			await server.close().catch(() => {});
		},
	};
}
