import { execFileSync } from "node:child_process";
import { copyFileSync, existsSync, mkdirSync, readFileSync, rmSync } from "node:fs";
import { join } from "node:path";
import { PYTHON, REPO, SPMM } from "./repoPaths.js";

// The materials of the accuracy study, made on first use and cached in bench/materials/ (ignored
// by git): the raw synthetic BTF and an SPMM fitted from it. Folders are named relative to the
// repository, which the dev server serves at its root, so each is also a URL path.

const TIERS = ["full", "high", "medium", "low"];

const run = (command, args) => execFileSync(command, args, { stdio: ["ignore", "inherit", "inherit"] });
// The fit report is Python's json, which writes an exact level's PSNR as Infinity (and NaN where
// there is none): JSON.parse refuses those tokens, so they become 1e999 (parsed as Infinity) and null.
const readJson = (path) =>
	JSON.parse(
		readFileSync(join(REPO, path), "utf8").replace(
			/(?<=[:[,]\s*)(-?)Infinity|NaN(?=\s*[,\]}])/g,
			(token, sign) => (token === "NaN" ? "null" : `${sign}1e999`),
		),
	);

/**
 * tiny-weave 16² (seed 0: the BTF the demo's demo-weave was fitted from), as the float texture
 * array of bench/BTFMaterial.js (bench/btf_texture.py).
 * @returns {{url: string, meta: object, npz: string}} npz: its path on disk
 */
export function prepareBTF() {
	const dir = "bench/materials/tiny-weave-16";
	const npz = join(REPO, dir, "btf.npz");
	if (!existsSync(join(REPO, dir, "btf.json"))) {
		mkdirSync(join(REPO, dir), { recursive: true });
		run(SPMM, ["synth", "tiny-weave", npz, "--size", "16", "--seed", "0", "--quiet"]);
		run(PYTHON, [join(REPO, "bench/btf_texture.py"), npz, join(REPO, dir)]);
	}
	return { url: `/${dir}/`, meta: readJson(join(dir, "btf.json")), npz };
}

/** Bytes a packed tier ships, its preview image aside (the viewer never fetches it). */
export function shippedBytes(manifest) {
	return manifest.files.filter((f) => f.path !== "preview.png").reduce((a, f) => a + f.bytes, 0);
}

/**
 * The trade study's material: bench-weave, fitted here from the BTF with 4 LPCA components and
 * up to 4 lobes (a wider knob range than the demo's), packed at every tier, with its fit report.
 * The quick mode uses it when cached and the demo's demo-weave (same BTF, no report) otherwise.
 * @returns {{url: string, dir: string, report: object|null, tiers: Object<string, number>,
 *   manifest: object, btfUrl: string}} dir: relative to the repository
 */
export function prepareTradeMaterial(btf, { quick }) {
	const dir = "bench/materials/bench-weave";
	const material = (found) => ({
		...found,
		manifest: readJson(join(found.dir, "manifest.json")),
		btfUrl: btf.url,
	});
	if (!existsSync(join(REPO, dir, "full", "manifest.json"))) {
		if (quick) {
			return material({
				url: "/materials/demo-weave/manifest.json",
				dir: "public/materials/demo-weave",
				report: null,
				tiers: {},
			});
		}
		fitTradeMaterial(btf, join(REPO, dir));
	}
	const tiers = {};
	for (const tier of TIERS) tiers[tier] = shippedBytes(readJson(join(dir, tier, "manifest.json")));
	return material({
		url: `/${dir}/full/manifest.json`,
		dir: join(dir, "full"),
		report: readJson(join(dir, "fit-report.json")),
		tiers,
	});
}

function fitTradeMaterial(btf, dir) {
	const model = join(dir, "model.npz");
	mkdirSync(dir, { recursive: true });
	console.log("fitting bench/materials/bench-weave (once; about 2 minutes)");
	const fit = ["--clusters", "4", "--lpca", "4", "--max-lobes", "4", "--seed", "0", "--quiet"];
	run(SPMM, ["fit", btf.npz, model, ...fit]);
	for (const tier of TIERS) {
		rmSync(join(dir, tier), { recursive: true, force: true });
		const name = ["--name", "bench-weave", "--size-mm", "8", "8"];
		run(SPMM, ["pack", model, join(dir, tier), "--quality", tier, ...name]);
	}
	copyFileSync(join(dir, "model.report", "report.json"), join(dir, "fit-report.json"));
}

/**
 * The folder on disk of a material URL of the dev server: a repository path (bench/materials/…)
 * or, as Vite serves public/ at the root, one under public/.
 */
export function materialFolder(url) {
	const path = url.replace(/\/manifest\.json$/, "").replace(/^\//, "");
	return existsSync(join(REPO, path)) ? join(REPO, path) : join(REPO, "public", path);
}
