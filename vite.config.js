import { defineConfig } from "vite";
import { contentHashedAssets } from "./scripts/build/hashAssetNames.js";

// The built pages run under a strict Content-Security-Policy: scripts and styles from
// the site only, no eval, no inline script or style; data: and blob: only for images and
// fetches of the site's own decoders. 'wasm-unsafe-eval' lets three's zstd decoder (WebAssembly)
// read zstd-supercompressed KTX2 files. Not applied to the dev server, whose client injects
// styles.
// The glTF decoders (issue 17, docs/models.md) need nothing more: their WebAssembly compiles
// under 'wasm-unsafe-eval'; Draco and Basis run in workers made from blob: URLs (worker-src
// blob:), which inherit this policy and import nothing (the decoder's code is in the blob, the
// wasm is sent as bytes); the Basis transcoder's JavaScript is rewritten so that it needs no
// 'unsafe-eval' (src/viewer/decoders/withoutDynamicExecution.js), then fetched as a blob:
// (connect-src blob:), as GLTFLoader fetches a GLB's embedded KTX2 images.
export const CONTENT_SECURITY_POLICY = [
	"default-src 'self'",
	"script-src 'self' 'wasm-unsafe-eval'",
	"style-src 'self'",
	"img-src 'self' data: blob:",
	"connect-src 'self' data: blob:",
	"worker-src 'self' blob:",
	"object-src 'none'",
	"base-uri 'self'",
].join("; ");

/**
 * three's DRACOLoader and KTX2Loader name their default decoder files with `new URL(…,
 * import.meta.url)`, which Vite would emit too: the generic (non-glTF) Draco decoder (1 MB never
 * fetched) and a second copy of the Basis transcoder in the element build, which inlines assets.
 * The viewer gives both loaders the files it ships itself (src/viewer/decoders/, `?url`; issue
 * 17), so those URLs are marked for Vite to leave alone.
 */
export const threeDecoderUrls = {
	name: "spmm-three-decoder-urls",
	apply: "build",
	enforce: "pre",
	transform(code, id) {
		if (!/three\/examples\/jsm\/loaders\/(DRACOLoader|KTX2Loader)\.js$/.test(id)) return null;
		return { code: code.replaceAll("new URL( '", "new URL( /* @vite-ignore */ '"), map: null };
	},
};

const strictCsp = {
	name: "spmm-strict-csp",
	apply: "build",
	transformIndexHtml: (html) =>
		html.replace(
			"<head>",
			`<head>\n\t\t<meta http-equiv="Content-Security-Policy" content="${CONTENT_SECURITY_POLICY}" />`,
		),
};

export default defineConfig({
	// Relative asset URLs, so the built viewer works from any folder of a static host.
	base: "./",
	// Not a single-page app: unknown paths are 404s, not index.html (a missing material must fail).
	appType: "mpa",
	server: { host: "127.0.0.1", port: 5173 },
	preview: { host: "127.0.0.1", port: 4173 },
	build: {
		target: "es2022",
		// Three pages: the app, the viewer for iframes (docs/embedding.md) and the page of npm run
		// render (docs/render.md). rolldownOptions is Vite 8's name for rollupOptions.
		rolldownOptions: { input: { main: "index.html", embed: "embed.html", render: "render.html" } },
	},
	// The materials' and models' files get content-hashed names (docs/deploy.md: cached for a year).
	plugins: [strictCsp, threeDecoderUrls, contentHashedAssets()],
	test: {
		projects: [
			{
				extends: true,
				test: { name: "unit", include: ["tests/unit/**/*.test.js"], environment: "node" },
			},
			{
				extends: true,
				test: {
					name: "e2e",
					include: ["tests/e2e/**/*.test.js"],
					globalSetup: ["tests/e2e/globalSetup.js"],
					testTimeout: 120_000,
					hookTimeout: 120_000,
					fileParallelism: false,
				},
			},
		],
	},
});
