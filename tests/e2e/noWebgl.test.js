import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { launchBrowser } from "./browser.js";

// Without WebGL2 (issue 16): a browser or device that gives no WebGL2 context. The app shows why
// instead of an empty progress bar forever; embed.html sends its parent one error event
// {code: "no-webgl", message} instead of silence. WebGL2 is taken away before any script runs,
// in every frame (puppeteer's evaluateOnNewDocument): getContext("webgl2") returns null, as a
// blocked GPU gives.
function noWebgl2() {
	const getContext = HTMLCanvasElement.prototype.getContext;
	HTMLCanvasElement.prototype.getContext = function (type, ...rest) {
		return type === "webgl2" ? null : getContext.call(this, type, ...rest);
	};
}

/** A page without WebGL2 at `path`, recording console errors and page errors. */
async function openWithoutWebgl2(browser, path) {
	const page = await browser.newPage();
	page.problems = [];
	page.on("console", (m) => m.type() === "error" && page.problems.push(`console: ${m.text()}`));
	page.on("pageerror", (e) => page.problems.push(`page error: ${e.message}`));
	await page.evaluateOnNewDocument(noWebgl2);
	await page.goto(new URL(path, inject("baseUrl")).href, { waitUntil: "load" });
	return page;
}

// three logs its own failure before it throws; that line is expected here, nothing else.
const unexpected = (page) => page.problems.filter((p) => !p.includes("Error creating WebGL context"));

describe("without WebGL2", () => {
	let browser;
	beforeAll(async () => {
		browser = await launchBrowser();
	});
	afterAll(() => browser?.close());

	it("the app says why, in its error state, and loads nothing", async () => {
		const page = await openWithoutWebgl2(browser, "/?panel=0&width=200&height=150");
		await page.waitForFunction(() => document.body.dataset.state === "error", { timeout: 30_000 });
		const shown = await page.evaluate(() => ({
			status: document.getElementById("status").textContent,
			error: document.getElementById("error").textContent,
			errorHidden: document.getElementById("error").hidden,
			progressHidden: document.getElementById("progress").hidden,
			viewer: typeof window.spmmViewer,
		}));
		expect(shown).toMatchObject({
			status: "The 3D viewer cannot start in this browser.",
			errorHidden: false,
			progressHidden: true,
			viewer: "undefined",
		});
		expect(shown.error).toContain("needs WebGL 2");
		expect(unexpected(page)).toEqual([]);
		await page.close();
	});

	it("embed.html sends its parent one error event, and no ready", async () => {
		const page = await openWithoutWebgl2(browser, "/tests/e2e/embedHost.html");
		await page.waitForFunction(() => window.host.received.length > 0, { timeout: 30_000 });
		await new Promise((resolve) => setTimeout(resolve, 500)); // nothing else follows
		const received = await page.evaluate(() => window.host.received);
		expect(received).toEqual([
			expect.objectContaining({
				type: "event",
				event: "error",
				detail: { code: "no-webgl", message: expect.stringContaining("needs WebGL 2") },
			}),
		]);
		expect(unexpected(page)).toEqual([]);
		await page.close();
	});
});
