import { join } from "node:path";
import { createServer } from "vite";
import { launchChromium } from "../scripts/headless/launchChromium.js";
import { REPO } from "./repoPaths.js";

/**
 * Serves the repository with Vite on a free port of 127.0.0.1 and opens `path` (bench/frame.html) in
 * headless Chromium (scripts/headless/launchChromium.js: SwiftShader, or a GPU with the same
 * flags). `call(name, ...args)` runs window[name] of the page and throws when the page has
 * reported an error since (a frame time of a broken scene means nothing).
 * @returns {Promise<{call: (name: string, ...args: any[]) => Promise<any>, close: () => Promise<void>}>}
 */
export async function openFramePage(path = "/bench/frame.html") {
	const server = await createServer({
		root: REPO,
		configFile: join(REPO, "vite.config.js"),
		// No file watching and no HMR, as scripts/render/startServer.js: an edit of a source file
		// in the checkout during a long run would reload the page and end the run.
		server: { port: 0, strictPort: false, host: "127.0.0.1", watch: null, hmr: false },
		logLevel: "warn",
	});
	let browser;
	const close = async () => {
		await browser?.close();
		await server.close();
	};
	try {
		await server.listen();
		browser = await launchChromium({ protocolTimeout: 3_600_000 }); // long reference renders are one call
		const page = await browser.newPage();
		const problems = [];
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		page.on("pageerror", (e) => problems.push(e.message));
		page.setDefaultTimeout(3_600_000);
		await page.goto(new URL(path, server.resolvedUrls.local[0]).href);
		await page.waitForFunction(() => window.benchReady === true);
		const call = async (name, ...args) => {
			const result = await page.evaluate((n, a) => window[n](...a), name, args);
			if (problems.length) throw new Error(`bench: the page reported: ${problems.join("; ")}`);
			return result;
		};
		return { call, close };
	} catch (error) {
		await close().catch(() => {});
		throw error;
	}
}
