import { createHash } from "node:crypto";
import { existsSync, readdirSync, readFileSync, renameSync, writeFileSync } from "node:fs";
import { basename, dirname, extname, join, posix, relative, resolve } from "node:path";

// Content-hashed names for the static build's data (issue 16: assets cached for a long time).
// Vite hashes the JavaScript and CSS it bundles; the materials, models and environments are
// copied from public/ as they are. After the build this renames every file a material's
// manifest lists to `name.<first 16 hex digits of its SHA-256>.ext` (the manifest's own hash:
// the viewer checks every file against it anyway) and every model to the hash of its bytes, and
// rewrites the manifests and scenes that name them. Manifests and scenes keep their names: they
// are the entry points, small, and served to be revalidated (docs/deploy.md); so is a material's
// preview.png. Every rewritten
// JSON file is written to a temporary name and renamed, so none is ever half-written.

const HASH_DIGITS = 16;
// Kept by name: pages and the app's swatches show a material's preview without reading its
// manifest (docs/format.md), so it is revalidated rather than cached for good.
const STABLE_NAMES = new Set(["preview.png"]);

/** `residual.ktx2` + a SHA-256 → `residual.373a1336293212b2.ktx2`. */
export function hashedName(name, sha256) {
	if (!/^[0-9a-f]{64}$/.test(sha256)) throw new Error(`hashedName: ${sha256} is not a SHA-256 in hex`);
	const ext = extname(name);
	return `${name.slice(0, name.length - ext.length)}.${sha256.slice(0, HASH_DIGITS)}${ext}`;
}

const sha256Of = (bytes) => createHash("sha256").update(bytes).digest("hex");

function writeJson(file, value) {
	const temporary = `${file}.tmp-${process.pid}`;
	writeFileSync(temporary, `${JSON.stringify(value, null, "\t")}\n`);
	renameSync(temporary, file);
}

/** A JSON value with every string in `names` (old → new) replaced. */
function renamed(value, names) {
	if (typeof value === "string") return names.get(value) ?? value;
	if (Array.isArray(value)) return value.map((v) => renamed(v, names));
	if (value && typeof value === "object")
		return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, renamed(v, names)]));
	return value;
}

/**
 * Renames one material folder's files to hashed names and rewrites its manifest; returns the
 * renames (old → new, names within the folder). Throws naming the file when one is missing or
 * its bytes do not have the SHA-256 the manifest lists (the build would ship a broken material).
 */
export function hashMaterialFolder(folder) {
	const manifestFile = join(folder, "manifest.json");
	const manifest = JSON.parse(readFileSync(manifestFile, "utf8"));
	const names = new Map();
	for (const entry of manifest.files ?? []) {
		if (STABLE_NAMES.has(entry.path)) continue;
		const file = join(folder, entry.path);
		if (!existsSync(file))
			throw new Error(`${manifestFile}: field files lists ${entry.path}, which is not there`);
		const actual = sha256Of(readFileSync(file));
		if (actual !== entry.sha256)
			throw new Error(`${file}: SHA-256 ${actual}, the manifest lists ${entry.sha256}`);
		names.set(
			entry.path,
			posix.join(posix.dirname(entry.path), hashedName(basename(entry.path), entry.sha256)),
		);
	}
	for (const [from, to] of names) renameSync(join(folder, from), join(folder, to));
	writeJson(manifestFile, renamed(manifest, names));
	return names;
}

/**
 * Hashes the names of the built site's data under `outDir`: every `materials/<name>/` with a
 * manifest, every `models/*.glb`, and the model URLs of every `scenes/*.json`. Returns
 * {materials, models} counts of renamed files.
 */
export function hashAssetNames(outDir) {
	let materials = 0;
	const materialsDir = join(outDir, "materials");
	if (existsSync(materialsDir))
		for (const name of readdirSync(materialsDir)) {
			const folder = join(materialsDir, name);
			if (existsSync(join(folder, "manifest.json"))) materials += hashMaterialFolder(folder).size;
		}
	const models = new Map(); // absolute old path → absolute new path
	const modelsDir = join(outDir, "models");
	if (existsSync(modelsDir))
		for (const name of readdirSync(modelsDir).filter((n) => n.endsWith(".glb"))) {
			const from = join(modelsDir, name);
			const to = join(modelsDir, hashedName(name, sha256Of(readFileSync(from))));
			renameSync(from, to);
			models.set(from, to);
		}
	const scenesDir = join(outDir, "scenes");
	if (existsSync(scenesDir))
		for (const name of readdirSync(scenesDir).filter((n) => n.endsWith(".json"))) {
			const file = join(scenesDir, name);
			const scene = JSON.parse(readFileSync(file, "utf8"));
			let changed = false;
			for (const model of scene.models ?? []) {
				const target = models.get(join(dirname(file), model.url ?? ""));
				if (!target) continue;
				model.url = relative(dirname(file), target).split("\\").join("/");
				changed = true;
			}
			if (changed) writeJson(file, scene);
		}
	return { materials, models: models.size };
}

/** The Vite plugin: after a build, the data in the output folder gets hashed names. */
export function contentHashedAssets() {
	let outDir;
	return {
		name: "spmm-content-hashed-assets",
		apply: "build",
		configResolved(config) {
			outDir = resolve(config.root, config.build.outDir);
		},
		closeBundle() {
			if (outDir) hashAssetNames(outDir);
		},
	};
}
