import { readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";
import { EXIT, fail } from "./exitCodes.js";
import { FORMAT_NAMES, LOSSY } from "./outputFormat.js";

// The command line of npm run render: its options, their checks and the usage text.

export const REPO = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..");

const readJson = (path) => JSON.parse(readFileSync(join(REPO, path), "utf8"));

/** The canvas size limits in pixels, shared with the scene schema (schemas/constants.json). */
export const CANVAS = Object.freeze(readJson("schemas/constants.json").canvas);
/** Samples per pixel: the default when the scene gives none, and the most (schemas/constants.json). */
export const SAMPLING = Object.freeze(readJson("schemas/constants.json").sampling);
export const DEFAULT_SIZE = Object.freeze({ width: 800, height: 600 });
export const DEFAULT_TIMEOUT_S = 120; // SwiftShader on two cores takes tens of seconds for a large scene

/** The preset names the scene schema allows (one list, in schemas/scene.schema.json). */
export function qualityPresets() {
	const schema = readJson("schemas/scene.schema.json");
	return schema.properties.quality.oneOf.find((s) => s.enum).enum;
}

export const usage = () => `usage: npm run render -- SCENE.json OUT.png [options]
       npm run render -- JOBS.json OUT_DIR/ [options]
       node scripts/render.mjs SCENE.json OUT.png [options]

Renders a scene file (schemas/scene.schema.json) to a PNG in headless Chromium with
SwiftShader. Relative URLs in the scene resolve against the scene file's own folder, and every
file read (models, materials and what they name) must lie inside the root folder: the scene
file's folder, or --root. http(s) and other absolute URLs are refused. The picture is the
converged mean of --samples jittered samples per pixel (docs/rendering.md), a fixed sequence:
the same input gives the same PNG bytes on the same Chromium.

A JOBS.json (a "jobs" list, docs/render.md) renders every job into the folder OUT_DIR with
one server, one Chromium and one page, and writes OUT_DIR/summary.json; the options below then
override every job's. It exits 0 when every job passed, else with the highest exit code of a
failed job.

options:
  --root DIR         serve this folder, which holds the scene file (default: the scene's folder)
  --width N          width in pixels, ${CANVAS.minSize}-${CANVAS.maxSize} (default: the scene's canvas, else ${DEFAULT_SIZE.width})
  --height N         height in pixels (default: the scene's canvas, else ${DEFAULT_SIZE.height})
  --quality PRESET   override the scene's quality preset: ${qualityPresets().join(", ")}
  --samples N        samples per pixel, 1-${SAMPLING.maxSamples} (default: the scene's samples, else ${SAMPLING.defaultSamples});
                     each costs about one frame
  --environment ENV  override the scene's environment: studio (the one the viewer ships), none, or
                     a .hdr / .exr path relative to the scene file (docs/environment.md)
  --background BG    override the background: #rrggbb, transparent or environment
  --exposure X       override the exposure (a multiplier before tone mapping, 0.001-1000)
  --tone-mapping TM  override the tone mapping: ${TONE_MAPPING_NAMES.join(", ")}
  --shadow X         override the contact shadow's intensity, 0-1
  --format F         the output: ${FORMAT_NAMES.join(", ")} (png16: 16 bits a channel); default: the
                     output's extension (.png, .jpg, .jpeg, .webp), else png
  --jpeg-quality Q   the quality of jpeg and webp, 0-1 (default: the browser's, 0.92 and 0.8)
  --transparent      the same as --background transparent (not with jpeg)
  --dist             render with the built app in dist/ (npm run build first)
  --timeout SECONDS  give up after this long (default ${DEFAULT_TIMEOUT_S})
  --verbose          a line for each step (server, loads, each file fetched, each job)
  --quiet            nothing but errors (by default: one summary line)
  --help             this text

exit codes:
  0  the image was written (a batch: every job's)
  1  an unexpected error (a bug)
  2  bad usage (arguments, a --root that does not hold the scene)
  3  the scene file is unreadable or invalid, or names a file outside the root (the message names the field)
  4  an asset (model, material or one of its files) failed to load or is outside the root (the message names the URL)
  5  the renderer could not start or finish: Vite, Chromium, WebGL2, a shader, a timeout
  6  the output could not be written (no partial file is left)
  129, 130, 143  interrupted by SIGHUP, SIGINT, SIGTERM (nothing is left behind)

Chromium: $CHROME_PATH, else a system Chromium or Chrome (scripts/headless/findChromium.js).`;

/** The tone mappings the scene schema allows. */
const TONE_MAPPING_NAMES = readJson("schemas/scene.schema.json").properties.toneMapping.enum;

/** A number option within [min, max], or undefined when absent; RenderError(2) otherwise. */
function numberOption(values, name, min, max) {
	if (values[name] === undefined) return undefined;
	const x = Number(values[name]);
	if (values[name].trim() === "" || !Number.isFinite(x) || x < min || x > max) {
		fail(EXIT.usage, `--${name} ${values[name]}: a number from ${min} to ${max} is needed`);
	}
	return x;
}

/**
 * The lighting overrides (issue 15): {environment?: "studio" | "none" | path, background?,
 * exposure?, toneMapping?, shadow?}, checked here so a typo is a usage error (exit 2).
 */
function lightingOptions(values) {
	const options = {};
	if (values.environment !== undefined) {
		if (values.environment === "") fail(EXIT.usage, "--environment: studio, none or a file is needed");
		options.environment = values.environment;
	}
	if (values.background !== undefined) {
		if (
			!/^#[0-9a-fA-F]{6}$/.test(values.background) &&
			!["transparent", "environment"].includes(values.background)
		)
			fail(EXIT.usage, `--background ${values.background}: #rrggbb, transparent or environment is needed`);
		options.background = values.background;
	}
	const exposure = numberOption(values, "exposure", 0.001, 1000);
	if (exposure !== undefined) options.exposure = exposure;
	const toneMapping = values["tone-mapping"];
	if (toneMapping !== undefined) {
		if (!TONE_MAPPING_NAMES.includes(toneMapping))
			fail(EXIT.usage, `--tone-mapping ${toneMapping}: not one of ${TONE_MAPPING_NAMES.join(", ")}`);
		options.toneMapping = toneMapping;
	}
	const shadow = numberOption(values, "shadow", 0, 1);
	if (shadow !== undefined) options.shadow = shadow;
	return options;
}

/**
 * --format and --jpeg-quality: {format?, jpegQuality?}. The format is checked against the output's
 * extension later, where it is known whether the output is a file or a batch's folder.
 */
function outputOptions(values, lighting) {
	const options = {};
	if (values.format !== undefined) {
		if (!FORMAT_NAMES.includes(values.format))
			fail(EXIT.usage, `--format ${values.format}: not one of ${FORMAT_NAMES.join(", ")}`);
		options.format = values.format;
	}
	const quality = numberOption(values, "jpeg-quality", 0, 1);
	if (quality !== undefined) {
		// Without --format, a batch's jobs may be of either kind: the quality applies to the lossy ones.
		if (options.format !== undefined && !LOSSY.includes(options.format))
			fail(EXIT.usage, `--jpeg-quality: only for ${LOSSY.join(" and ")}, not ${options.format}`);
		options.jpegQuality = quality;
	}
	if (options.format === "jpeg" && lighting.background === "transparent")
		fail(EXIT.usage, "--background transparent: jpeg has no alpha channel; use png, png16 or webp");
	return options;
}

/** The options of a command line (without node and the script); throws RenderError(2). */
export function parseRenderArgs(argv) {
	let parsed;
	try {
		parsed = parseArgs({
			args: argv,
			allowPositionals: true,
			options: {
				root: { type: "string" },
				width: { type: "string" },
				height: { type: "string" },
				quality: { type: "string" },
				samples: { type: "string" },
				environment: { type: "string" },
				background: { type: "string" },
				exposure: { type: "string" },
				"tone-mapping": { type: "string" },
				shadow: { type: "string" },
				format: { type: "string" },
				"jpeg-quality": { type: "string" },
				transparent: { type: "boolean", default: false },
				dist: { type: "boolean", default: false },
				timeout: { type: "string" },
				quiet: { type: "boolean", default: false },
				verbose: { type: "boolean", default: false },
				help: { type: "boolean", default: false },
			},
		});
	} catch (error) {
		fail(EXIT.usage, error.message);
	}
	const { values, positionals } = parsed;
	if (values.help) return { help: true };
	if (positionals.length !== 2) {
		fail(EXIT.usage, `expected a scene file and an output PNG, got ${positionals.length} arguments`);
	}
	const size = (name) => {
		if (values[name] === undefined) return undefined;
		const n = Number(values[name]);
		if (!/^\d+$/.test(values[name]) || n < CANVAS.minSize || n > CANVAS.maxSize) {
			fail(
				EXIT.usage,
				`--${name} ${values[name]}: an integer from ${CANVAS.minSize} to ${CANVAS.maxSize} is needed`,
			);
		}
		return n;
	};
	const presets = qualityPresets();
	if (values.quality !== undefined && !presets.includes(values.quality)) {
		fail(EXIT.usage, `--quality ${values.quality}: not a preset; known: ${presets.join(", ")}`);
	}
	let samples;
	if (values.samples !== undefined) {
		samples = Number(values.samples);
		if (!/^\d+$/.test(values.samples) || samples < 1 || samples > SAMPLING.maxSamples) {
			fail(EXIT.usage, `--samples ${values.samples}: an integer from 1 to ${SAMPLING.maxSamples} is needed`);
		}
	}
	const timeout = values.timeout === undefined ? DEFAULT_TIMEOUT_S : Number(values.timeout);
	if (!(timeout > 0) || !Number.isFinite(timeout)) {
		fail(EXIT.usage, `--timeout ${values.timeout}: a positive number of seconds is needed`);
	}
	if (values.root === "") fail(EXIT.usage, "--root: a folder is needed");
	if (values.quiet && values.verbose) fail(EXIT.usage, "--quiet and --verbose: one or the other");
	const lighting = lightingOptions(values);
	if (values.transparent) {
		if (lighting.background !== undefined && lighting.background !== "transparent")
			fail(EXIT.usage, `--transparent and --background ${lighting.background}: one or the other`);
		lighting.background = "transparent";
	}
	const output = outputOptions(values, lighting);
	return {
		scene: positionals[0],
		out: positionals[1],
		root: values.root,
		width: size("width"),
		height: size("height"),
		quality: values.quality,
		samples,
		lighting,
		...output,
		dist: values.dist,
		timeoutMs: timeout * 1000,
		quiet: values.quiet,
		verbose: values.verbose,
	};
}
