import { existsSync, readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { shaderFiles } from "../../src/material/shaderLibrary.js";

// README, "Shader accuracy": every GLSL function of the viewer's shaders that computes a value
// has a numpy twin of the same name in tools/spmm/core/. The rules this file checks:
//
// 1. A value function is every function definition in `shaderFiles` whose return type is not
//    void: float, int, bool, vecN, ivecN, matN, a struct, anything.
// 2. Each is named by a comment `Twin of spmm.core.MODULE.NAME` in its own file (above the
//    function or in the file's header), NAME being the function's own name, unless
//    NOT_TWINNED lists it with its reason. Every such comment names a function of its file.
// 3. tools/spmm/core/MODULE.py exists and defines `def NAME(` at its top level, and NAME is
//    public (no leading underscore: a twin is part of the module's interface).
// 4. The arguments match, counted so that the two languages' forms of the same thing count
//    alike:
//    - GLSL: an `out` parameter is not counted (the twin returns it with its value: find_triangle
//      returns (index, lambda)); a direction table, a sampler2D with the ivec4 sections and ivec3
//      shape that follow it, counts as one (the twin's Triangulation, or its hull).
//    - Python: a leading `data` is not counted (the packed textures and direction tables,
//      spmm.core.evaluate.EvaluationData, that the shader reads as uniforms); a parameter with a
//      default may be left out (the shader's defines and live-edit uniforms, `knobs` or
//      `lookup`, or an argument the GLSL always passes, lobe_frame's `twist`).
//    The GLSL count must lie between the twin's required count and its required plus defaulted.

/** GLSL functions without a twin of their own name, each with why. */
const NOT_TWINNED = {
	log1p: "stands in for numpy.log1p, which GLSL ES 3.00 lacks (shaders/float32_math.glsl)",
	sin_cos:
		"stands in for numpy.sin and numpy.cos, which GLSL ES 3.00 promises only to 2^-11 (shaders/float32_math.glsl)",
	spmm_lobe:
		"one lobe slot's fetches and frame, a step of lobe_sum_packed (its twin, spmm.core.evaluate.lobe_sum_packed, reads material.table_entry)",
	spmm_fetch_texel:
		"spmm_prepare_texel under another name where SPMM_UNOPTIMISED & 4 (benchmarks only) recomputes it per light; its twin is spmm.core.evaluate.spmm_prepare_texel",
};

const TWIN = /Twin of spmm\.core\.(\w+)\.(\w+)/g;
const NOT_A_TYPE = new Set(["else", "return", "case", "default"]);
const NOT_A_NAME = new Set(["if", "for", "while", "switch"]);

function stripGlslComments(source) {
	return source.replace(/\/\*[\s\S]*?\*\//g, " ").replace(/\/\/[^\n]*/g, "");
}

/** Every function definition of a GLSL source: {type, name, params: [{qualifiers, type}]}. */
function glslFunctions(source) {
	const code = stripGlslComments(source);
	const found = [];
	const definition =
		/^[ \t]*(?:(?:highp|mediump|lowp)\s+)?([A-Za-z_]\w*)\s+([A-Za-z_]\w*)\s*\(([^()]*)\)\s*\{/gm;
	for (const [, type, name, list] of code.matchAll(definition)) {
		if (NOT_A_TYPE.has(type) || NOT_A_NAME.has(name)) continue;
		const params = list
			.split(",")
			.map((p) => p.trim())
			.filter((p) => p !== "" && p !== "void")
			.map((p) => {
				const words = p.replace(/\[.*\]/, "").split(/\s+/);
				return { qualifiers: words.slice(0, -2), type: words.at(-2) };
			});
		found.push({ type, name, params });
	}
	return found;
}

/** The GLSL argument count of rule 4. */
function glslArity(params) {
	let count = 0;
	for (let i = 0; i < params.length; i++) {
		if (params[i].qualifiers.includes("out")) continue;
		count++;
		if (params[i].type === "sampler2D") {
			if (params[i + 1]?.type === "ivec4") i++;
			if (params[i + 1]?.type === "ivec3") i++;
		}
	}
	return count;
}

/** Top-level commas of a Python parameter list split it into parameters. */
function splitTopLevel(text) {
	const parts = [];
	let depth = 0;
	let start = 0;
	for (let i = 0; i < text.length; i++) {
		const c = text[i];
		if ("([{".includes(c)) depth++;
		else if (")]}".includes(c)) depth--;
		else if (c === "," && depth === 0) {
			parts.push(text.slice(start, i));
			start = i + 1;
		}
	}
	parts.push(text.slice(start));
	return parts.map((p) => p.trim()).filter((p) => p !== "" && p !== "*" && p !== "/");
}

/** {required, optional, variadic} of `def name(` in a Python source, or null where none. */
function pythonSignature(source, name) {
	const match = new RegExp(`^def ${name}\\(`, "m").exec(source);
	if (!match) return null;
	let depth = 1;
	let i = match.index + match[0].length;
	const start = i;
	for (; i < source.length && depth > 0; i++) {
		if (source[i] === "(") depth++;
		else if (source[i] === ")") depth--;
	}
	const params = splitTopLevel(source.slice(start, i - 1)).map((p) => ({
		name: p.split(/[:=]/)[0].trim(),
		defaulted: p.includes("="),
	}));
	const variadic = params.some((p) => p.name.startsWith("*"));
	const fixed = params.filter((p) => !p.name.startsWith("*"));
	if (fixed[0]?.name === "data") fixed.shift();
	const required = fixed.filter((p) => !p.defaulted).length;
	return { required, optional: fixed.length - required, variadic };
}

/**
 * Every breach of the rules above in a set of GLSL files, as messages naming file and function.
 *
 * @param {Record<string, string>} files - GLSL path → source
 * @param {(module: string) => string | null} readModule - the source of spmm.core.MODULE, or null
 */
function twinProblems(files, readModule, notTwinned = NOT_TWINNED) {
	const problems = [];
	for (const [path, source] of Object.entries(files)) {
		const defined = glslFunctions(source);
		const twins = new Map();
		for (const [, module, name] of stripToComments(source).matchAll(TWIN)) {
			if (!defined.some((f) => f.name === name)) {
				problems.push(`${path}: "Twin of spmm.core.${module}.${name}" names no function of this file`);
			}
			twins.set(name, module);
		}
		for (const f of defined) {
			if (f.type === "void" || f.name in notTwinned) continue;
			const module = twins.get(f.name);
			if (!module) {
				problems.push(`${path}: ${f.name} has no "Twin of spmm.core.MODULE.${f.name}" comment`);
				continue;
			}
			const where = `${path}: ${f.name}, twin spmm.core.${module}.${f.name}`;
			if (f.name.startsWith("_")) problems.push(`${where}: a private name`);
			const python = readModule(module);
			if (python === null) {
				problems.push(`${where}: no module tools/spmm/core/${module}.py`);
				continue;
			}
			const signature = pythonSignature(python, f.name);
			if (!signature) {
				problems.push(`${where}: tools/spmm/core/${module}.py has no top-level def ${f.name}(`);
				continue;
			}
			const arity = glslArity(f.params);
			const most = signature.variadic ? Number.POSITIVE_INFINITY : signature.required + signature.optional;
			if (arity < signature.required || arity > most) {
				problems.push(
					`${where}: ${arity} GLSL arguments, the twin takes ${signature.required}` +
						(signature.optional ? ` to ${most}` : ""),
				);
			}
		}
	}
	return problems;
}

/** The comments of a GLSL source, where the twin lines live. */
function stripToComments(source) {
	return [...source.matchAll(/\/\/[^\n]*|\/\*[\s\S]*?\*\//g)].map((m) => m[0]).join("\n");
}

function readCoreModule(module) {
	const path = `tools/spmm/core/${module}.py`;
	return existsSync(path) ? readFileSync(path, "utf8") : null;
}

describe("numpy twins of the GLSL functions", () => {
	it("finds every function that returns a value, whatever its type", () => {
		const all = Object.values(shaderFiles).flatMap(glslFunctions);
		const names = all.filter((f) => f.type !== "void").map((f) => f.name);
		expect(names).toEqual(
			expect.arrayContaining([
				"lobe_frame", // mat3
				"inside_triangle", // bool
				"spmm_prepare", // a struct
				"spmm_prepare_texel",
				"select_texel", // ivec3
				"spmm_random",
				"pcg4d", // uvec4
				"is_nan", // bvec2
				"direction_weights", // a struct
				"find_triangle", // int, with an out parameter
				"spmm_light",
				"half_vector",
				"schlick",
			]),
		);
		expect(new Set(names).size).toBeGreaterThanOrEqual(30);
		expect(all.filter((f) => f.name === "main").map((f) => f.type)).toEqual(["void", "void"]);
	});

	it("gives every one a twin of the same name and arguments in the module its comment names", () => {
		expect(twinProblems(shaderFiles, readCoreModule)).toEqual([]);
	});

	it("lets through only the listed stand-ins for numpy built-ins, each with its reason", () => {
		const names = new Set(Object.values(shaderFiles).flatMap((s) => glslFunctions(s).map((f) => f.name)));
		for (const [name, reason] of Object.entries(NOT_TWINNED)) {
			expect(names.has(name), name).toBe(true);
			expect(reason.length).toBeGreaterThan(20);
		}
	});

	describe("the check itself", () => {
		const module =
			"def good(wi, wo):\n    pass\n\n\ndef frame(normal, twist=0.0):\n    pass\n\n\ndef _hidden(a):\n    pass\n\n\ndef step(data, f, wi, knobs=Knobs(1, 2)):\n    pass\n";
		const read = (m) => (m === "mod" ? module : null);
		const check = (glsl) => twinProblems({ "x.glsl": glsl }, read, {});

		it("accepts a twin that matches", () => {
			expect(
				check("// Twin of spmm.core.mod.good.\nfloat good(vec3 wi, vec3 wo) {\n\treturn 0.0;\n}"),
			).toEqual([]);
			expect(check("// Twin of spmm.core.mod.frame.\nmat3 frame(vec3 normal, float twist) {}")).toEqual([]);
			expect(check("// Twin of spmm.core.mod.step.\nvec3 step(SPMMFragment f, vec3 wi) {}")).toEqual([]);
		});

		it("rejects a function without a twin comment, even returning a struct or a bool", () => {
			expect(check("Thing good(vec3 wi, vec3 wo) {}")).toEqual([
				'x.glsl: good has no "Twin of spmm.core.MODULE.good" comment',
			]);
			expect(check("bool good(vec3 wi, vec3 wo) {}")).toHaveLength(1);
			expect(check("void good(vec3 wi, vec3 wo) {}")).toEqual([]);
		});

		it("rejects a twin in another module, a missing module, a private name, a stale comment", () => {
			expect(check("// Twin of spmm.core.nope.good.\nfloat good(vec3 wi, vec3 wo) {}")).toEqual([
				"x.glsl: good, twin spmm.core.nope.good: no module tools/spmm/core/nope.py",
			]);
			expect(check("// Twin of spmm.core.mod.other.\nfloat other(vec3 wi) {}")).toEqual([
				"x.glsl: other, twin spmm.core.mod.other: tools/spmm/core/mod.py has no top-level def other(",
			]);
			expect(check("// Twin of spmm.core.mod._hidden.\nfloat _hidden(float a) {}")).toEqual([
				"x.glsl: _hidden, twin spmm.core.mod._hidden: a private name",
			]);
			expect(check("// Twin of spmm.core.mod.good.\nfloat nothing(vec3 a) {}")).toContain(
				'x.glsl: "Twin of spmm.core.mod.good" names no function of this file',
			);
		});

		it("rejects a different argument count, counting out parameters and direction tables as the rule says", () => {
			expect(check("// Twin of spmm.core.mod.good.\nfloat good(vec3 h) {}")).toEqual([
				"x.glsl: good, twin spmm.core.mod.good: 1 GLSL arguments, the twin takes 2",
			]);
			expect(check("// Twin of spmm.core.mod.frame.\nmat3 frame(vec3 n, float t, float u) {}")).toEqual([
				"x.glsl: frame, twin spmm.core.mod.frame: 3 GLSL arguments, the twin takes 1 to 2",
			]);
			expect(
				check(
					"// Twin of spmm.core.mod.good.\nint good(vec2 p, sampler2D t, ivec4 s, ivec3 shape, out vec3 l) {}",
				),
			).toEqual([]);
			expect(check("// Twin of spmm.core.mod.good.\nint good(vec2 p, sampler2D t, int k) {}")).toHaveLength(
				1,
			);
		});
	});
});
