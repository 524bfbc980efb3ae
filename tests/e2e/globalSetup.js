import { createServer } from "vite";
import { findChromium } from "../../scripts/headless/findChromium.js";

// One Vite dev server for all browser tests; its address and the Chromium to drive reach the
// tests through vitest's provide/inject.
export default async function setup({ provide }) {
	const executablePath = findChromium();
	const server = await createServer({
		configFile: "vite.config.js",
		// No HMR and no file watching: an edit to the sources during a run must not reload the pages
		// under test (a reload destroys their execution context mid-test).
		server: { port: 0, strictPort: false, host: "127.0.0.1", hmr: false, watch: null },
		logLevel: "warn",
	});
	await server.listen();
	provide("baseUrl", server.resolvedUrls.local[0]);
	provide("chromium", executablePath);
	return () => server.close();
}
