import { readdirSync, readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { upgradeMaterial, upgradeQuality, upgradeScene } from "../../src/viewer/upgradeScene.js";
import { validateKnobs, validateScene } from "../../src/viewer/validateScene.js";

const scene = (name = "demo") => JSON.parse(readFileSync(`public/scenes/${name}.json`, "utf8"));
/** The demo as version 1 wrote it: none of version 2's lighting fields (issue 15). */
function version1(s) {
	s.version = 1;
	for (const key of ["environment", "exposure", "toneMapping", "shadow"]) delete s[key];
	s.background = "#20242a";
	for (const light of s.lights) delete light.castShadow;
	return s;
}

describe("validateScene", () => {
	it.each(readdirSync("public/scenes").map((f) => f.replace(/\.json$/, "")))(
		"accepts the shipped scene %s",
		(name) => {
			expect(validateScene(scene(name))).toBeTruthy();
		},
	);

	it("accepts the examples of docs/scene.md", () => {
		const blocks = [...readFileSync("docs/scene.md", "utf8").matchAll(/```json\n([\s\S]*?)```/g)];
		expect(blocks).toHaveLength(2);
		const [current, older] = blocks.map(([, text]) => upgradeScene(validateScene(JSON.parse(text))));
		expect(older.quality).toBe(current.quality);
		expect(older.knobs).toEqual(current.knobs);
		expect(older.materials[0].knobs).toEqual(current.materials[0].knobs);
	});

	it("accepts knobs for the scene and for a material, and the older forms", () => {
		const s = scene();
		s.knobs = { maxLobes: 2, residual: "mean", lpcaComponents: 0, families: ["ward"] };
		s.materials[0].knobs = { families: ["lambertian", "ward"] };
		expect(validateScene(s)).toBe(s);
		const old = scene();
		old.quality = { maxLobes: 2, residual: "mean" };
		old.materials[1].families = ["lambertian"];
		expect(validateScene(old)).toBe(old);
	});

	it("reads version 1 as no environment, and version 2 without one as the studio environment", () => {
		const old = upgradeScene(validateScene(version1(scene())));
		expect(old.version).toBe(2);
		expect(old.environment).toBeNull();
		const current = scene();
		delete current.environment;
		expect(upgradeScene(validateScene(current)).environment).toEqual({});
		expect(upgradeScene(validateScene(scene())).environment).toEqual(scene().environment);
	});

	it.each([
		["a future version", (s) => (s.version = 3), "field version: 3 is not supported"],
		[
			"version 0",
			(s) => (s.version = 0),
			"field version: 0 is not supported; this viewer reads versions 1 and 2",
		],
		[
			"a version 1 scene with an environment",
			(s) => Object.assign(s, { version: 1, environment: {} }),
			"field environment: a version 2 field; the scene says version 1",
		],
		[
			"a version 1 scene with an environment background",
			(s) => Object.assign(version1(s), { background: "environment" }),
			"field background: a version 2 field",
		],
		[
			"a version 1 light that casts a shadow",
			(s) => {
				version1(s).lights[0].castShadow = true;
			},
			"field lights/0/castShadow: a version 2 field",
		],
		["an environment of 0 lights", (s) => (s.environment = { lights: 0 }), "field environment"],
		["an environment of 65 lights", (s) => (s.environment = { lights: 65 }), "field environment"],
		["an unknown sampling", (s) => (s.environment = { sampling: "random" }), "field environment"],
		["a javascript: environment", (s) => (s.environment = { url: "javascript:x" }), "field environment"],
		["an unknown tone mapping", (s) => (s.toneMapping = "reinhard"), "field toneMapping"],
		["exposure 0", (s) => (s.exposure = 0), "field exposure"],
		["a contact shadow above 1", (s) => (s.shadow = { intensity: 2 }), "field shadow/intensity"],
		["an unknown background word", (s) => (s.background = "white"), "field background"],
		["another format", (s) => (s.format = "gltf"), "field format"],
		["a missing field", (s) => delete s.assignments, 'required property "assignments"'],
		["an unknown field", (s) => (s.extra = 1), "field extra: unknown field"],
		["a bad id", (s) => (s.models[0].id = "../x"), "field models/0/id"],
		[
			"a duplicate id",
			(s) => s.materials.push({ ...s.materials[0] }),
			"field materials/5/id: denim is used twice",
		],
		[
			"an assignment to an unknown model",
			(s) => (s.assignments[0].model = "hat"),
			"field assignments/0/model: no model hat",
		],
		[
			"an assignment of an unknown material",
			(s) => (s.assignments[0].material = "silk"),
			"field assignments/0/material: no material silk",
		],
		["a javascript: URL", (s) => (s.models[0].url = "javascript:alert(1)"), "field models/0/url"],
		["a light without a direction", (s) => delete s.lights[0].direction, "field lights/0"],
		["a two-component direction", (s) => (s.lights[0].direction = [0, 1]), "field lights/0/direction"],
		["more than 16 lights", (s) => (s.lights = Array(17).fill(s.lights[0])), "field lights"],
		["a negative intensity", (s) => (s.lights[0].intensity = -1), "field lights/0/intensity"],
		["an unknown quality preset", (s) => (s.quality = "ultra"), "field quality"],
		["a bad knob", (s) => (s.quality = { maxLobes: 0 }), "field quality"],
		["a tiny canvas", (s) => (s.canvas = { width: 4, height: 600 }), "field canvas/width"],
		["a bad colour", (s) => (s.background = "red"), "field background"],
		["a negative tiling scale", (s) => (s.assignments[0].scale = -2), "field assignments/0/scale"],
		["an unknown lobe family", (s) => (s.materials[0].families = ["phong"]), "field materials/0/families/0"],
		["an unknown knob", (s) => (s.knobs = { lobes: 2 }), "field knobs/lobes: unknown field"],
		["too many lobes", (s) => (s.knobs = { maxLobes: 17 }), "field knobs/maxLobes"],
		[
			"a material knob out of range",
			(s) => (s.materials[2].knobs = { lpcaComponents: 65 }),
			"field materials/2/knobs/lpcaComponents",
		],
		[
			"an edit among the knobs",
			(s) => (s.materials[0].knobs = { tint: [1, 1, 1] }),
			"field materials/0/knobs",
		],
		[
			"knobs given twice, as quality too",
			(s) => Object.assign(s, { quality: { maxLobes: 2 }, knobs: { residual: "mean" } }),
			"field knobs: the scene gives knobs as quality too",
		],
		[
			"families given twice",
			(s) => Object.assign(s.materials[3], { families: ["ward"], knobs: { families: ["ward"] } }),
			"field materials/3/families: the older form of knobs.families",
		],
	])("refuses %s and names the field", (_, mutate, message) => {
		const s = scene();
		mutate(s);
		expect(() => validateScene(s, "s.json")).toThrow(message);
		expect(() => validateScene(s, "s.json")).toThrow(/^s\.json: /);
	});
});

describe("validateKnobs", () => {
	it("accepts knobs and names the field of bad ones", () => {
		expect(validateKnobs({ maxLobes: 1, families: [] })).toEqual({ maxLobes: 1, families: [] });
		expect(() => validateKnobs({ maxLobes: 0 }, "setKnobs")).toThrow(/^setKnobs: field maxLobes: /);
		expect(() => validateKnobs({ roughnessScale: 2 }, "setKnobs")).toThrow(
			"setKnobs: field roughnessScale: unknown field",
		);
		expect(() => validateKnobs("full", "setKnobs")).toThrow(/^setKnobs: /);
	});

	it("accepts the relief knobs of issue 14 on a material and the scene, within their range", () => {
		const s = scene();
		s.knobs = { parallaxSteps: 0 };
		s.materials[0].knobs = { parallaxSteps: 64, shadowing: false };
		expect(validateScene(s)).toBe(s);
		for (const [knobs, field] of [
			[{ parallaxSteps: 65 }, "parallaxSteps"],
			[{ parallaxSteps: -1 }, "parallaxSteps"],
			[{ parallaxSteps: 2.5 }, "parallaxSteps"],
			[{ shadowing: "yes" }, "shadowing"],
		]) {
			expect(() => validateKnobs(knobs, "setKnobs"), JSON.stringify(knobs)).toThrow(
				`setKnobs: field ${field}: `,
			);
			const bad = scene();
			bad.materials[0].knobs = knobs;
			expect(() => validateScene(bad, "s.json")).toThrow(`s.json: field materials/0/knobs/${field}: `);
		}
	});
});

describe("upgradeScene", () => {
	it("leaves a scene in the current form as it is, with the preset full when it names none", () => {
		const s = scene();
		s.knobs = { maxLobes: 3 };
		expect(upgradeScene(s)).toEqual(s);
		const { quality: _, ...none } = scene();
		expect(upgradeScene(none)).toEqual({ ...none, quality: "full" });
	});

	it("reads quality as knobs as the preset full with those knobs, and families as a material knob", () => {
		const s = scene();
		s.quality = { maxLobes: 2, residual: "mean" };
		s.materials[1] = { ...s.materials[1], tint: [1, 0.5, 0.5], families: ["lambertian"] };
		const up = upgradeScene(s);
		expect(up.quality).toBe("full");
		expect(up.knobs).toEqual({ maxLobes: 2, residual: "mean" });
		expect(up.materials[1]).toEqual({
			id: s.materials[1].id,
			url: s.materials[1].url,
			tint: [1, 0.5, 0.5],
			knobs: { families: ["lambertian"] },
		});
		expect(up.materials[0]).toEqual(s.materials[0]);
		expect(s.quality).toEqual({ maxLobes: 2, residual: "mean" }); // the input is not changed
	});

	it("upgrades a quality value and a material's settings on their own", () => {
		expect(upgradeQuality("fast")).toEqual({ quality: "fast", knobs: {} });
		expect(upgradeQuality(undefined)).toEqual({ quality: "full", knobs: {} });
		expect(upgradeQuality({ lpcaComponents: 1 })).toEqual({ quality: "full", knobs: { lpcaComponents: 1 } });
		expect(upgradeMaterial({ families: ["ward"], knobs: { maxLobes: 1 } })).toEqual({
			knobs: { maxLobes: 1, families: ["ward"] },
		});
		expect(upgradeMaterial({ residualStrength: 0 })).toEqual({ residualStrength: 0 });
	});
});
