import { defineConfig } from "vite";
import { threeDecoderUrls } from "./vite.config.js";

// `npm run build:element`: <spmm-viewer> as a package (issue 16; docs/element.md): Vite's library
// mode, one ES module with three inside, in dist-element/. Its assets (the studio environment) are
// inlined, so the one file is all a page needs; so are the glTF decoders (issue 17, docs/models.md),
// as data: URLs in the chunks fetched only for a model that needs one.
export default defineConfig({
	plugins: [threeDecoderUrls],
	publicDir: false, // the demo's scenes, models and materials are not part of the package
	build: {
		target: "es2022",
		outDir: "dist-element",
		emptyOutDir: true,
		lib: { entry: "src/element/spmm-viewer.js", formats: ["es"], fileName: () => "spmm-viewer.js" },
		// A page loads this one file as it is: minified whitespace too, which library mode leaves
		// for the bundlers of library users.
		rolldownOptions: { output: { minify: true } },
	},
});
