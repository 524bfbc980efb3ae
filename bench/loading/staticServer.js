import { readFileSync, statSync } from "node:fs";
import { createServer } from "node:http";
import { extname, join, normalize } from "node:path";
import { gzipSync } from "node:zlib";

// A static server for the built site, as a host would serve it (docs/deploy.md): the right
// types, and gzip when the browser accepts it for every type that gzip makes smaller (the text
// types, and the GLB models, the .hdr environment and the KTX2 atlases, all uncompressed
// binaries); PNG, already deflated, as it is. No caching headers: every run starts cold.
/** The content type a static host serves each of the site's file types as (docs/deploy.md). */
export const CONTENT_TYPES = {
	".html": "text/html",
	".js": "text/javascript",
	".css": "text/css",
	".json": "application/json",
	".svg": "image/svg+xml",
	".png": "image/png",
	".glb": "model/gltf-binary",
	".ktx2": "image/ktx2",
	".hdr": "application/octet-stream",
	".wasm": "application/wasm", // the glTF decoders (docs/models.md)
};
const COMPRESSED = new Set([".html", ".js", ".css", ".json", ".svg", ".glb", ".hdr", ".ktx2", ".wasm"]);

/** Serves `root` on a free port of 127.0.0.1; resolves to {origin, close}. */
export async function serveStatic(root) {
	const gzipped = new Map(); // file → gzip -9 bytes
	const server = createServer((request, response) => {
		const path = decodeURIComponent(new URL(request.url, "http://x").pathname);
		const file = normalize(join(root, path === "/" ? "index.html" : path));
		if (!file.startsWith(normalize(root))) return response.writeHead(403).end();
		try {
			if (!statSync(file).isFile()) throw new Error("not a file");
		} catch {
			return response.writeHead(404).end();
		}
		const ext = extname(file);
		const headers = { "content-type": CONTENT_TYPES[ext] ?? "application/octet-stream" };
		let body = readFileSync(file);
		if (COMPRESSED.has(ext) && /\bgzip\b/.test(request.headers["accept-encoding"] ?? "")) {
			if (!gzipped.has(file)) gzipped.set(file, gzipSync(body, { level: 9 }));
			body = gzipped.get(file);
			headers["content-encoding"] = "gzip";
		}
		headers["content-length"] = body.length;
		response.writeHead(200, headers).end(body);
	});
	await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
	return {
		origin: `http://127.0.0.1:${server.address().port}`,
		close: () => new Promise((resolve) => server.close(resolve)),
	};
}
