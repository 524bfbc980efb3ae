import { execFileSync } from "node:child_process";
import { readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { extname, join, normalize } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { CONTENT_TYPES } from "../../bench/loading/staticServer.js";
import { launchBrowser } from "./browser.js";

// The static build: `vite build` output served from a sub-path of a plain static
// server renders the demo, requests nothing outside its own folder, and runs under the strict
// Content-Security-Policy that the build adds (vite.config.js), with no console error; its data
// files have content-hashed names.
const DIST = "tests/e2e/__output__/dist";
const PREFIX = "/some/deep/sub-path/";

describe("the static build", () => {
	let server;
	let origin;
	let browser;
	beforeAll(async () => {
		execFileSync("node_modules/.bin/vite", [
			"build",
			"--outDir",
			DIST,
			"--emptyOutDir",
			"--logLevel",
			"warn",
		]);
		server = createServer((request, response) => {
			const path = decodeURIComponent(new URL(request.url, "http://x").pathname);
			if (!path.startsWith(PREFIX)) return response.writeHead(404).end();
			const file = normalize(join(DIST, path.slice(PREFIX.length) || "index.html"));
			if (!file.startsWith(normalize(DIST))) return response.writeHead(403).end();
			try {
				if (!statSync(file).isFile()) throw new Error("not a file");
				response.writeHead(200, {
					"content-type": CONTENT_TYPES[extname(file)] ?? "application/octet-stream",
				});
				response.end(readFileSync(file));
			} catch {
				response.writeHead(404).end();
			}
		});
		await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
		origin = `http://127.0.0.1:${server.address().port}`;
		browser = await launchBrowser();
	});
	afterAll(async () => {
		await browser?.close();
		server?.close();
	});

	it("works from a sub-path, fetches only its own files and keeps to its CSP", async () => {
		const page = await browser.newPage();
		const requests = [];
		const problems = [];
		page.on("request", (r) => requests.push(r.url()));
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		page.on("pageerror", (e) => problems.push(e.message));
		await page.goto(`${origin}${PREFIX}index.html?width=200&height=150`);
		await page.waitForFunction(() => document.body.dataset.state !== "loading", { timeout: 90_000 });
		expect(await page.evaluate(() => document.body.dataset.state)).toBe("ready");
		const csp = await page.$eval('meta[http-equiv="Content-Security-Policy"]', (m) => m.content);
		expect(csp).toContain("script-src 'self'");
		expect(csp).not.toContain("unsafe-inline");
		const png = await page.evaluate(async () => Array.from(await window.spmmViewer.screenshot()));
		expect(png.length).toBeGreaterThan(1000);
		const outside = requests.filter(
			(url) => !url.startsWith(`${origin}${PREFIX}`) && !url.startsWith("data:"),
		);
		expect(outside).toEqual([]);
		expect(requests.some((url) => url.endsWith(".ktx2"))).toBe(true);
		// Content-hashed names (scripts/build/hashAssetNames.js, docs/deploy.md): every material file
		// and model the page fetched carries 16 hex digits of its SHA-256; entry points keep theirs.
		const data = requests.filter((url) => /\.(ktx2|glb)$|\/directions[^/]*\.json$/.test(url));
		expect(data.length).toBeGreaterThan(10);
		for (const url of data) expect(url).toMatch(/\.[0-9a-f]{16}\.(ktx2|glb|json)$/);
		expect(requests.filter((url) => url.endsWith("/manifest.json")).length).toBe(5);
		expect(problems).toEqual([]);
		await page.close();
	});

	it("runs the iframe page, the <spmm-viewer> element, under the same CSP", async () => {
		const page = await browser.newPage();
		const problems = [];
		page.on("console", (m) => m.type() === "error" && problems.push(m.text()));
		page.on("pageerror", (e) => problems.push(e.message));
		await page.setViewport({ width: 200, height: 150 });
		await page.goto(`${origin}${PREFIX}embed.html?scene=scenes/demo.json`);
		// The element's styles are an adopted sheet: a <style> in its shadow root would be refused.
		await page.waitForFunction(
			() => window.spmm && document.querySelector("spmm-viewer")?.viewer?.getStats().materials === 5,
			{
				timeout: 90_000,
			},
		);
		const box = await page.$eval("spmm-viewer", (e) => {
			const r = e.shadowRoot.querySelector("canvas").getBoundingClientRect();
			return [r.width, r.height];
		});
		expect(box).toEqual([200, 150]);
		expect(problems).toEqual([]);
		await page.close();
	});
});
