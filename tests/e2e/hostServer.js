import { readFileSync } from "node:fs";
import { createServer } from "node:http";

// The partner page (tests/e2e/embedHost.html and .js) served on a port of its own, so that it is
// another origin of the same site as the viewer: Chromium keeps such frames in one process, and
// only there does it log a postMessage whose target origin is not the recipient's (a warning in the
// host's console; issue 17). localhost against 127.0.0.1 is another site: that warning is dropped.
const FILES = { "/embedHost.html": "text/html", "/embedHost.js": "text/javascript" };

/** Starts it on a free port of 127.0.0.1; resolves to {origin, close()}. */
export async function startHostServer() {
	const server = createServer((request, response) => {
		const path = new URL(request.url, "http://host").pathname;
		if (!Object.hasOwn(FILES, path)) {
			response.writeHead(404).end();
			return;
		}
		response.writeHead(200, { "content-type": FILES[path], "cache-control": "no-store" });
		response.end(readFileSync(`tests/e2e${path}`));
	});
	await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
	return {
		origin: `http://127.0.0.1:${server.address().port}`,
		close: () => new Promise((resolve) => server.close(resolve)),
	};
}
