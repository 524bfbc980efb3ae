import { readFileSync } from "node:fs";
import { isAbsolute, join, normalize, resolve } from "node:path";
import { isInside } from "./confinePath.js";
import { EXIT, fail } from "./exitCodes.js";
import { FORMAT_NAMES, LOSSY, outputFormat } from "./outputFormat.js";
import { CANVAS, qualityPresets, REPO, SAMPLING } from "./renderArgs.js";

// A batch of renders (issue 17, "Batch rendering"; docs/render.md, "Batch rendering"): a jobs
// document {defaults?, jobs: [...]}, each job a scene file and an output plus what it changes
// (a camera, assignments, the preset, knobs, size, samples, format, lighting), checked field by
// field before the browser starts, the errors naming the job's index and the field. What is in a
// scene file (a camera's values, a material id) is checked with the scene, job by job.

const TONE_MAPPINGS = JSON.parse(readFileSync(join(REPO, "schemas/scene.schema.json"), "utf8")).properties
	.toneMapping.enum;

/** Fields a job or the defaults may have, each with its check (a message, or null when fine). */
const FIELDS = {
	scene: (v) => (typeof v === "string" && v !== "" ? null : "a path to a scene file is needed"),
	out: (v) => (typeof v === "string" && v !== "" ? null : "a file name inside the output folder is needed"),
	camera: (v) => (isObject(v) ? null : "a camera {position, target, fovDeg} is needed"),
	assignments: (v) =>
		Array.isArray(v) && v.every(isObject) ? null : "a list of assignments {model, slot, material} is needed",
	quality: (v) =>
		qualityPresets().includes(v) ? null : `not a preset; known: ${qualityPresets().join(", ")}`,
	knobs: (v) => (isObject(v) ? null : "an object of knobs is needed"),
	width: (v) => size(v),
	height: (v) => size(v),
	samples: (v) =>
		Number.isInteger(v) && v >= 1 && v <= SAMPLING.maxSamples
			? null
			: `an integer from 1 to ${SAMPLING.maxSamples} is needed`,
	format: (v) => (FORMAT_NAMES.includes(v) ? null : `not one of ${FORMAT_NAMES.join(", ")}`),
	jpegQuality: (v) => (typeof v === "number" && v >= 0 && v <= 1 ? null : "a number from 0 to 1 is needed"),
	background: (v) =>
		typeof v === "string" && (/^#[0-9a-fA-F]{6}$/.test(v) || ["transparent", "environment"].includes(v))
			? null
			: "#rrggbb, transparent or environment is needed",
	environment: (v) => (typeof v === "string" && v !== "" ? null : "studio, none or a file is needed"),
	exposure: (v) =>
		typeof v === "number" && v >= 0.001 && v <= 1000 ? null : "a number from 0.001 to 1000 is needed",
	toneMapping: (v) => (TONE_MAPPINGS.includes(v) ? null : `not one of ${TONE_MAPPINGS.join(", ")}`),
	shadow: (v) => (typeof v === "number" && v >= 0 && v <= 1 ? null : "a number from 0 to 1 is needed"),
};
const LIGHTING = ["environment", "background", "exposure", "toneMapping", "shadow"];
const DEFAULT_FIELDS = Object.keys(FIELDS).filter((name) => name !== "out");

function isObject(v) {
	return typeof v === "object" && v !== null && !Array.isArray(v);
}

function size(v) {
	return Number.isInteger(v) && v >= CANVAS.minSize && v <= CANVAS.maxSize
		? null
		: `an integer from ${CANVAS.minSize} to ${CANVAS.maxSize} is needed`;
}

/** Whether a parsed JSON document is a jobs document (its top level has "jobs"), not a scene. */
export function isJobsDocument(document) {
	return isObject(document) && "jobs" in document;
}

/** Checks the fields of a job (or of the defaults) at `path` ("jobs/3"); throws RenderError(3). */
function checkFields(entry, path, allowed, source) {
	if (!isObject(entry)) fail(EXIT.scene, `${source}: field ${path}: an object is needed`);
	for (const [name, value] of Object.entries(entry)) {
		if (!allowed.includes(name)) {
			fail(
				EXIT.scene,
				`${source}: field ${path}/${name}: not a field of a job; known: ${allowed.join(", ")}`,
			);
		}
		const problem = FIELDS[name](value);
		if (problem) fail(EXIT.scene, `${source}: field ${path}/${name}: ${JSON.stringify(value)}: ${problem}`);
	}
}

/**
 * The jobs of a jobs document (or a list of jobs), each with its defaults and `overrides` (the
 * command line's, which win over every job's, as they do over a scene's) merged in, checked.
 * @param {object | object[]} input - {defaults?, jobs: [...]} or the jobs alone
 * @param {{source?: string, baseDir: string, outDir?: string, overrides?: object}} options -
 *   source: the jobs file, for messages; baseDir: where the scenes' paths start (the jobs file's
 *   folder); outDir: the output folder (absolute): every out must lie inside it, and no two the
 *   same; overrides: {width?, height?, samples?, quality?, format?, jpegQuality?, lighting?}
 * @returns {object[]} {index, where, scene (absolute), name (out as given), out (absolute when
 *   outDir), format, jpegQuality?, width?, height?, samples?, quality?, knobs?, camera?,
 *   assignments?, lighting}
 */
export function parseJobs(input, { source = "jobs", baseDir, outDir, overrides = {} }) {
	const document = Array.isArray(input) ? { jobs: input } : input;
	if (!isObject(document)) fail(EXIT.scene, `${source}: a jobs document {defaults?, jobs: [...]} is needed`);
	for (const name of Object.keys(document))
		if (name !== "defaults" && name !== "jobs")
			fail(EXIT.scene, `${source}: field ${name}: not a field of a jobs document; known: defaults, jobs`);
	const defaults = document.defaults ?? {};
	checkFields(defaults, "defaults", DEFAULT_FIELDS, source);
	if (!Array.isArray(document.jobs) || document.jobs.length === 0) {
		fail(EXIT.scene, `${source}: field jobs: a list of at least one job is needed`);
	}
	const { lighting: lightingOverrides = {}, ...rest } = overrides;
	const outs = new Map(); // resolved output → the index of the job that writes it
	return document.jobs.map((entry, index) => {
		const path = `jobs/${index}`;
		checkFields(entry, path, Object.keys(FIELDS), source);
		const job = { ...defaults, ...entry };
		for (const [name, value] of Object.entries({ ...rest, ...lightingOverrides }))
			if (value !== undefined) job[name] = value;
		const at = (field) => `${source}: field ${path}/${field}`;
		if (job.scene === undefined) fail(EXIT.scene, `${at("scene")}: missing (in the job or its defaults)`);
		if (job.out === undefined) fail(EXIT.scene, `${at("out")}: missing`);
		const format = outputFormat(job.out, job.format);
		if (format.error) fail(EXIT.scene, `${at("format")}: ${format.error}`);
		if (job.jpegQuality !== undefined && !LOSSY.includes(format.format) && entry.jpegQuality !== undefined) {
			fail(EXIT.scene, `${at("jpegQuality")}: only for ${LOSSY.join(" and ")}, not ${format.format}`);
		}
		if (format.format === "jpeg" && job.background === "transparent") {
			fail(
				EXIT.scene,
				`${at("background")}: transparent, but jpeg has no alpha channel; use png, png16 or webp`,
			);
		}
		let out;
		if (outDir !== undefined) {
			if (isAbsolute(job.out) || job.out.includes("\\"))
				fail(EXIT.scene, `${at("out")}: ${job.out}: write it relative to the output folder`);
			out = resolve(outDir, normalize(job.out));
			if (!isInside(outDir, out) || out === outDir)
				fail(EXIT.scene, `${at("out")}: ${job.out} leaves the output folder ${outDir}`);
			if (out === join(outDir, "summary.json"))
				fail(EXIT.scene, `${at("out")}: summary.json is the batch's own summary`);
			const other = outs.get(out);
			if (other !== undefined) fail(EXIT.scene, `${at("out")}: ${job.out} is also jobs/${other}/out`);
			outs.set(out, index);
		}
		const lighting = Object.fromEntries(LIGHTING.filter((n) => job[n] !== undefined).map((n) => [n, job[n]]));
		const picked = Object.fromEntries(
			["width", "height", "samples", "quality", "knobs", "camera", "assignments", "jpegQuality"]
				.filter((n) => job[n] !== undefined)
				.map((n) => [n, job[n]]),
		);
		return {
			index,
			where: `${source}: ${path}`,
			scene: resolve(baseDir, job.scene),
			name: job.out,
			...(out !== undefined ? { out } : {}),
			format: format.format,
			...picked,
			lighting,
		};
	});
}
