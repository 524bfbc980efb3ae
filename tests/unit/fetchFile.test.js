import { createServer } from "node:http";
import { gzipSync } from "node:zlib";
import { afterAll, afterEach, beforeAll, describe, expect, it, vi } from "vitest";
import { fetchBytes, fetchJSON, parseJSON, urlName } from "../../src/material/fetchFile.js";

// The one fetch helper (src/material/fetchFile.js) against a real HTTP server on 127.0.0.1: bytes,
// JSON, progress, size limits, and an error naming the URL for every way a fetch fails.
const BODY = Buffer.from(
	JSON.stringify({ format: "spmm-scene", values: Array.from({ length: 500 }, (_, i) => i) }),
);
let server;
let base;
let closedPort;

const routes = {
	"/scene.json": (res) => res.writeHead(200, { "content-length": BODY.length }).end(BODY),
	// No Content-Length: the body comes in chunks whose total the client learns at the end.
	"/chunked.json": (res) => {
		res.writeHead(200);
		res.write(BODY.subarray(0, 100));
		setTimeout(() => res.end(BODY.subarray(100)), 10);
	},
	// Gzipped, as a host serves models and atlases (docs/deploy.md): Content-Length counts the wire.
	"/gzipped.json": (res) => {
		const body = gzipSync(BODY);
		res.writeHead(200, { "content-length": body.length, "content-encoding": "gzip" }).end(body);
	},
	"/missing.json": (res) => res.writeHead(404, "Not Found").end(),
	"/broken.json": (res) => res.writeHead(500, "Disk On Fire").end(),
	"/not-json.json": (res) => res.writeHead(200).end("{ format: spmm"),
	// Promises more than it sends, then hangs up.
	"/cut.bin": (res) => {
		res.writeHead(200, { "content-length": 1000 });
		res.write(Buffer.alloc(100));
		setTimeout(() => res.destroy(), 10);
	},
};

beforeAll(async () => {
	server = createServer((req, res) =>
		(routes[new URL(req.url, "http://x").pathname] ?? routes["/missing.json"])(res),
	);
	await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
	base = `http://127.0.0.1:${server.address().port}`;
	// A port that was open a moment ago and is closed now: nothing answers there.
	const spare = createServer();
	await new Promise((resolve) => spare.listen(0, "127.0.0.1", resolve));
	closedPort = spare.address().port;
	await new Promise((resolve) => spare.close(resolve));
});
afterAll(() => server?.close());
afterEach(() => vi.unstubAllGlobals());

describe("fetchBytes", () => {
	it("returns the bytes and reports progress up to the Content-Length", async () => {
		const progress = [];
		const bytes = await fetchBytes(`${base}/scene.json`, { onProgress: (...p) => progress.push(p) });
		expect(Buffer.from(bytes).equals(BODY)).toBe(true);
		expect(progress.length).toBeGreaterThan(0);
		expect(progress.at(-1)).toEqual([BODY.length, BODY.length]);
		expect(progress.every(([, total]) => total === BODY.length)).toBe(true);
	});

	it("reads a body without Content-Length, the total growing with it", async () => {
		const progress = [];
		const bytes = await fetchBytes(`${base}/chunked.json`, { onProgress: (...p) => progress.push(p) });
		expect(bytes.byteLength).toBe(BODY.length);
		expect(progress.length).toBeGreaterThanOrEqual(2);
		for (const [loaded, total] of progress) expect(total).toBe(loaded);
	});

	it("names the URL and the HTTP status", async () => {
		await expect(fetchBytes(`${base}/missing.json`)).rejects.toThrow(
			`${base}/missing.json: HTTP 404 Not Found`,
		);
		await expect(fetchBytes(`${base}/broken.json`)).rejects.toThrow(
			`${base}/broken.json: HTTP 500 Disk On Fire`,
		);
	});

	it("refuses a body over maxBytes, declared or streamed", async () => {
		const maxBytes = BODY.length - 1;
		await expect(fetchBytes(`${base}/scene.json`, { maxBytes })).rejects.toThrow(
			`${base}/scene.json: larger than ${maxBytes} bytes`,
		);
		await expect(fetchBytes(`${base}/chunked.json`, { maxBytes })).rejects.toThrow(
			`${base}/chunked.json: larger than ${maxBytes} bytes`,
		);
		expect((await fetchBytes(`${base}/scene.json`, { maxBytes: BODY.length })).byteLength).toBe(BODY.length);
	});

	it("says that a refused request is likely a cross-origin or CSP block, naming the URL", async () => {
		const url = `http://127.0.0.1:${closedPort}/materials/x/manifest.json`;
		const error = await fetchBytes(url).catch((e) => e);
		expect(error.message).toMatch(new RegExp(`^${url.replaceAll(".", "\\.")}: the request failed \\(`));
		expect(error.message).toContain("cross-origin request");
		expect(error.message).toContain("Content-Security-Policy");
		expect(error.cause).toBeInstanceOf(TypeError);
	});

	it("names the URL when the download breaks off", async () => {
		await expect(fetchBytes(`${base}/cut.bin`)).rejects.toThrow(`${base}/cut.bin: the download broke off`);
	});

	it("fetches with the function it is given", async () => {
		const seen = [];
		const fetch = async (url) => {
			seen.push(String(url));
			return new Response("[1, 2]", { status: 200 });
		};
		expect(await fetchJSON("https://cdn.example.com/a.json", { fetch })).toEqual([1, 2]);
		expect(seen).toEqual(["https://cdn.example.com/a.json"]);
	});
});

describe("fetchJSON", () => {
	it("parses the document", async () => {
		expect((await fetchJSON(`${base}/scene.json`)).values).toHaveLength(500);
	});

	it("names the URL of a document that is not JSON", async () => {
		await expect(fetchJSON(`${base}/not-json.json`)).rejects.toThrow(
			`${base}/not-json.json: not valid JSON (`,
		);
		expect(() => parseJSON(new TextEncoder().encode("[1,"), "m/directions.json")).toThrow(
			/^m\/directions\.json: not valid JSON/,
		);
	});
});

describe("urlName", () => {
	it("is the path on the page's own origin and the whole URL elsewhere", () => {
		expect(urlName("https://cdn.example.com/m/manifest.json")).toBe(
			"https://cdn.example.com/m/manifest.json",
		);
		vi.stubGlobal("location", new URL(`${base}/index.html`));
		expect(urlName(`${base}/scenes/demo.json?v=2`)).toBe("/scenes/demo.json?v=2");
		expect(urlName("materials/x/manifest.json")).toBe("/materials/x/manifest.json");
		expect(urlName("https://cdn.example.com/m.json")).toBe("https://cdn.example.com/m.json");
	});
});

describe("fetchBytes of a compressed response", () => {
	it("reads the whole body and never reports more loaded than total", async () => {
		const progress = [];
		const buffer = await fetchBytes(`${base}/gzipped.json`, { onProgress: (l, t) => progress.push([l, t]) });
		expect(Buffer.from(buffer).equals(BODY)).toBe(true);
		expect(progress.length).toBeGreaterThan(0);
		for (const [loaded, total] of progress) expect(loaded).toBeLessThanOrEqual(total);
		expect(progress.at(-1)).toEqual([BODY.length, BODY.length]);
	});
});
