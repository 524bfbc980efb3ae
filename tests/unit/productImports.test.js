import { existsSync, readdirSync, readFileSync, statSync } from "node:fs";
import { dirname, join, normalize, relative } from "node:path";
import { describe, expect, it } from "vitest";

// Product code (the viewer's pages and the product scripts) must not need the tests or the
// benchmarks, and nothing under src/ may exist for the tests alone: walk the relative imports
// from the product entry points and check that every src/ file is reached and no tests/ or
// bench/ file is. (The Python side: tests/python/test_package_layout.py; the viewer's shader
// library: tests/unit/shaderLibrary.test.js.)

const PAGES = ["index.html", "embed.html", "render.html"];
// The product scripts, and the package entry of <spmm-viewer> (issue 16: npm run build:element).
const SCRIPT_ROOTS = [
	"scripts/render.mjs",
	"scripts/makeModels.mjs",
	"scripts/summarizeTests.mjs",
	"src/element/spmm-viewer.js",
];
const IMPORT =
	/(?:^|[\s;])(?:import|export)\s[^"';]*?from\s*["']([^"']+)["']|import\(\s*["']([^"']+)["']\s*\)|^import\s+["']([^"']+)["']/gm;

function filesUnder(dir) {
	return readdirSync(dir).flatMap((name) => {
		const path = join(dir, name);
		return statSync(path).isDirectory() ? filesUnder(path) : [path];
	});
}

/** Relative import targets of a JS module, as repository-relative paths. */
function importsOf(file) {
	const text = readFileSync(file, "utf8");
	const targets = [];
	for (const m of text.matchAll(IMPORT)) {
		const spec = m[1] ?? m[2] ?? m[3];
		if (!spec.startsWith(".")) continue;
		targets.push(normalize(join(dirname(file), spec.replace(/\?.*$/, ""))));
	}
	return targets;
}

/** Module scripts of an HTML page, as repository-relative paths. */
function pageScripts(page) {
	const html = readFileSync(page, "utf8");
	return [...html.matchAll(/<script[^>]*\bsrc="\/?([^"]+)"/g)].map((m) => normalize(m[1]));
}

function reachable(roots) {
	const seen = new Set();
	const stack = [...roots];
	while (stack.length) {
		const file = stack.pop();
		if (seen.has(file) || !/\.(m?js)$/.test(file) || !existsSync(file)) continue;
		seen.add(file);
		stack.push(...importsOf(file));
	}
	return seen;
}

const roots = [...PAGES.flatMap(pageScripts), ...SCRIPT_ROOTS];
const reached = reachable(roots);

describe("product code apart from test and benchmark code", () => {
	it("starts from every page's module script", () => {
		expect(PAGES.flatMap(pageScripts).sort()).toEqual([
			"src/app/main.js",
			"src/embed/main.js",
			"src/render/main.js",
		]);
	});

	it("reaches every JavaScript file under src/ from a page or a product script", () => {
		const unused = filesUnder("src")
			.filter((f) => f.endsWith(".js"))
			.filter((f) => !reached.has(f));
		expect(reached.size).toBeGreaterThan(50);
		expect(unused).toEqual([]);
	});

	it("never reaches into tests/ or bench/", () => {
		const leaks = [...reached].filter((f) => /^(tests|bench)\//.test(relative(".", f)));
		expect(leaks).toEqual([]);
	});

	it("would notice a file that only a test imports (the walk can fail)", () => {
		expect(reached.has("tests/e2e/harness/renderProbes.js")).toBe(false);
		expect(reachable(["tests/e2e/harness/renderProbes.js"]).has("src/material/spmmDefines.js")).toBe(true);
	});
});
