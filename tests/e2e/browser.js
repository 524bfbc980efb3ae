import { inject } from "vitest";
import { launchChromium } from "../../scripts/headless/launchChromium.js";

export function launchBrowser() {
	return launchChromium({ executablePath: inject("chromium") });
}

/**
 * Opens `path` on the test server and records every console error, page error and failed
 * request in page.problems; tests assert that list is empty (any console error fails).
 */
export async function openPage(browser, path, { width = 800, height = 600, deviceScaleFactor = 1 } = {}) {
	const page = await browser.newPage();
	await page.setViewport({ width, height, deviceScaleFactor });
	page.problems = [];
	page.on("console", (message) => {
		if (message.type() === "error") page.problems.push(`console: ${message.text()}`);
	});
	page.on("pageerror", (error) => page.problems.push(`page error: ${error.message}`));
	page.on("requestfailed", (request) => page.problems.push(`request failed: ${request.url()}`));
	page.on("response", (response) => {
		if (response.status() >= 400) page.problems.push(`HTTP ${response.status()}: ${response.url()}`);
	});
	await page.goto(new URL(path, inject("baseUrl")).href, { waitUntil: "load" });
	return page;
}

/** The WebGL renderer string, to confirm the tests run on SwiftShader. */
export function webglRenderer(page) {
	return page.evaluate(() => {
		const gl = document.createElement("canvas").getContext("webgl2");
		const info = gl.getExtension("WEBGL_debug_renderer_info");
		return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
	});
}
