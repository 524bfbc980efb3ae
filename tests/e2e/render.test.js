import { spawn } from "node:child_process";
import { createHash, randomBytes } from "node:crypto";
import {
	cpSync,
	existsSync,
	mkdirSync,
	mkdtempSync,
	readdirSync,
	readFileSync,
	realpathSync,
	rmSync,
	symlinkSync,
	writeFileSync,
} from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { PNG } from "pngjs";
import { afterAll, beforeAll, describe, expect, inject, it } from "vitest";
import { sphereGlb } from "./sphereGlb.js";

// npm run render (scripts/render.mjs, docs/render.md), run as a child process as a user runs it:
// exit codes, messages on stderr, the PNG. 128 × 96 and 2 samples per pixel (where samples are
// not under test): SwiftShader on two cores is slow.
const SCRIPT = resolve("scripts/render.mjs");
const SIZE = ["--width", "128", "--height", "96", "--samples", "2"];

/** Runs the command; `onStderr(text so far, child)` sees its standard error as it arrives. */
function render(args, env = {}, onStderr = () => {}) {
	return new Promise((done, failed) => {
		const start = Date.now();
		const child = spawn(process.execPath, [SCRIPT, ...args], {
			env: { ...process.env, CHROME_PATH: inject("chromium"), ...env },
			stdio: ["ignore", "pipe", "pipe"],
		});
		let stdout = "";
		let stderr = "";
		child.stdout.on("data", (chunk) => {
			stdout += chunk;
		});
		child.stderr.on("data", (chunk) => {
			stderr += chunk;
			onStderr(stderr, child);
		});
		child.on("error", failed);
		child.on("close", (code, signal) =>
			done({ code, signal, stdout, stderr, seconds: (Date.now() - start) / 1000 }),
		);
	});
}

const sha256 = (path) => createHash("sha256").update(readFileSync(path)).digest("hex");

/** A GLB's JSON and binary chunks (glTF 2.0, section 4.4: a 12-byte header, then chunks). */
function glbChunks(glb) {
	const jsonLength = glb.readUInt32LE(12);
	const json = JSON.parse(glb.subarray(20, 20 + jsonLength).toString("utf8"));
	const binLength = glb.readUInt32LE(20 + jsonLength);
	return { json, bin: glb.subarray(28 + jsonLength, 28 + jsonLength + binLength) };
}

/** Every file public/scenes/demo.json loads is there (its shoe and materials come from other work). */
function demoComplete() {
	const scene = JSON.parse(readFileSync("public/scenes/demo.json", "utf8"));
	const used = new Set(scene.assignments.map((a) => a.material));
	return [...scene.models, ...scene.materials.filter((m) => used.has(m.id))].every((entry) =>
		existsSync(join("public/scenes", entry.url)),
	);
}

describe("npm run render", () => {
	let folder;
	let sphereScene; // a scene in a temporary folder: scenes/sphere.json, ../models, ../materials
	let subject; // public/scenes/demo.json when all of it is there, else sphereScene
	let subjectRoot; // the folder that holds the subject and all it names
	let firstBytes;
	const sphereRoot = () => ["--root", folder];

	beforeAll(() => {
		folder = mkdtempSync(join(tmpdir(), "spmm-render-"));
		mkdirSync(join(folder, "scenes"));
		mkdirSync(join(folder, "models"));
		writeFileSync(join(folder, "models", "sphere.glb"), sphereGlb({ slot: "fabric" }));
		cpSync("public/materials/demo-weave", join(folder, "materials", "weave"), { recursive: true });
		sphereScene = join(folder, "scenes", "sphere.json");
		writeScene(sphereScene, {});
		subject = demoComplete() ? "public/scenes/demo.json" : sphereScene;
		subjectRoot = subject === sphereScene ? folder : "public";
		if (subject !== "public/scenes/demo.json") {
			console.log(
				"public/scenes/demo.json is incomplete (its shoe or materials are missing); using",
				subject,
			);
		}
	});
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	function writeScene(path, changes) {
		const scene = {
			format: "spmm-scene",
			version: 1,
			models: [{ id: "ball", url: "../models/sphere.glb" }],
			materials: [{ id: "weave", url: "../materials/weave/manifest.json" }],
			assignments: [{ model: "ball", slot: "fabric", material: "weave" }],
			camera: { position: [0, 0.04, 0.3], target: [0, 0.04, 0], fovDeg: 30 },
			...changes,
		};
		mkdirSync(dirname(path), { recursive: true });
		writeFileSync(path, JSON.stringify(scene));
		return path;
	}

	it("renders a scene to a PNG of the size asked for, not uniform", async () => {
		const out = join(folder, "first.png");
		const result = await render([subject, out, ...SIZE, "--root", subjectRoot]);
		console.log(`${subject}: ${result.seconds.toFixed(1)} s\n${result.stderr}`);
		expect(result.code, result.stderr).toBe(0);
		// Quiet by default (issue 17): one summary line.
		expect(result.stderr).toMatch(
			/^render: wrote .*first\.png \(128×96, 2 sample\(s\), \d+ bytes\) in [\d.]+ s\n$/,
		);
		const image = PNG.sync.read(readFileSync(out));
		expect([image.width, image.height]).toEqual([128, 96]);
		const first = image.data.readUInt32LE(0);
		let differing = 0;
		for (let i = 0; i < image.data.length; i += 4) if (image.data.readUInt32LE(i) !== first) differing++;
		expect(differing / (128 * 96)).toBeGreaterThan(0.05);
		firstBytes = sha256(out);
	});

	it("gives the same bytes twice, and nothing on stderr with --quiet", async () => {
		const out = join(folder, "second.png");
		const result = await render([subject, out, ...SIZE, "--root", subjectRoot, "--quiet"]);
		expect(result.code, result.stderr).toBe(0);
		expect(result.stderr).toBe("");
		expect(sha256(out)).toBe(firstBytes);
	});

	it("accumulates the scene's samples, or --samples over them: the converged mean, the same bytes twice", async () => {
		const size = ["--width", "64", "--height", "48", ...sphereRoot()];
		const withSamples = writeScene(join(folder, "scenes", "samples.json"), { samples: 3 });
		const byScene = join(folder, "by-scene.png");
		const result = await render([withSamples, byScene, ...size, "--verbose"]);
		expect(result.code, result.stderr).toBe(0);
		expect(result.stderr).toMatch(/rendered on .*: loads .*, 3 sample\(s\) in /);
		expect(result.stderr).toContain("(64×48, 3 sample(s), ");
		const byOption = join(folder, "by-option.png");
		expect((await render([sphereScene, byOption, ...size, "--samples", "3", "--quiet"])).code).toBe(0);
		expect(sha256(byOption)).toBe(sha256(byScene)); // the same 3 samples, the same bytes
		const one = join(folder, "one.png");
		expect((await render([withSamples, one, ...size, "--samples", "1", "--quiet"])).code).toBe(0);
		expect(sha256(one)).not.toBe(sha256(byScene)); // the option wins, and jitter changes edges
	});

	it("resolves a scene's relative URLs against its own folder, anywhere on disk", async () => {
		// Its own copies, in a folder of its own: scene beside models/ and materials/.
		const own = join(folder, "elsewhere");
		cpSync(join(folder, "materials"), join(own, "assets", "materials"), { recursive: true });
		cpSync(join(folder, "models"), join(own, "assets", "models"), { recursive: true });
		const scene = writeScene(join(own, "scene.json"), {
			models: [{ id: "ball", url: "assets/models/sphere.glb" }],
			materials: [{ id: "weave", url: "./assets/materials/weave/manifest.json" }],
		});
		const out = join(own, "out.png");
		const result = await render([scene, out, ...SIZE, "--quality", "fast", "--verbose"]);
		expect(result.code, result.stderr).toBe(0);
		expect(result.stderr).toContain(join(own, "assets", "materials", "weave", "lobes.ktx2"));
		expect(PNG.sync.read(readFileSync(out)).width).toBe(128);
	});

	it("exits 3 naming the field of an invalid scene", async () => {
		const scene = writeScene(join(folder, "bad", "scene.json"), { lights: [{ direction: [0, 1] }] });
		const result = await render([scene, join(folder, "bad.png"), ...SIZE]);
		expect(result.code).toBe(3);
		expect(result.stderr).toMatch(/^render: .*scene\.json: field lights\/0\/direction: /m);
		expect(existsSync(join(folder, "bad.png"))).toBe(false);
	});

	it("exits 3 for JSON that does not parse, and for an http URL", async () => {
		const broken = join(folder, "broken.json");
		writeFileSync(broken, '{"format": ');
		const parse = await render([broken, join(folder, "x.png")]);
		expect(parse.code).toBe(3);
		expect(parse.stderr).toMatch(/render: .*broken\.json: not valid JSON/);
		const remote = writeScene(join(folder, "remote", "scene.json"), {
			models: [{ id: "ball", url: "https://example.com/sphere.glb" }],
		});
		const network = await render([remote, join(folder, "x.png")]);
		expect(network.code).toBe(3);
		expect(network.stderr).toMatch(
			/field models\/0\/url: https:\/\/example\.com\/sphere\.glb is an absolute URL/,
		);
	});

	it("exits 4 naming a model URL that is not there", async () => {
		const scene = writeScene(join(folder, "scenes", "missing.json"), {
			models: [{ id: "ball", url: "../models/nowhere.glb" }],
		});
		const result = await render([scene, join(folder, "missing.png"), ...SIZE, ...sphereRoot()]);
		expect(result.code).toBe(4);
		expect(result.stderr).toMatch(/field models\/0\/url: \.\.\/models\/nowhere\.glb not found/);
	});

	it("exits 4 naming a material's file that fails to load in the browser", async () => {
		const own = join(folder, "holes");
		cpSync(join(folder, "materials", "weave"), join(own, "weave"), { recursive: true });
		cpSync(join(folder, "models", "sphere.glb"), join(own, "sphere.glb"));
		rmSync(join(own, "weave", "lobes.ktx2"));
		const scene = writeScene(join(own, "scene.json"), {
			models: [{ id: "ball", url: "sphere.glb" }],
			materials: [{ id: "weave", url: "weave/manifest.json" }],
		});
		const result = await render([scene, join(own, "out.png"), ...SIZE, "--quiet"]);
		expect(result.code, result.stderr).toBe(4);
		expect(result.stderr).toContain("field materials/0/url: weave/manifest.json");
		expect(result.stderr).toContain(`${join(own, "weave", "lobes.ktx2")}: HTTP 404`);
		expect(readdirSync(own)).not.toContain("out.png");
	});

	it("renders under an environment file over a transparent background, and exits 4 for a bad one", async () => {
		mkdirSync(join(folder, "env"), { recursive: true });
		for (const file of ["spot.hdr", "nan.exr"])
			cpSync(join("tests/e2e/fixtures/environments", file), join(folder, "env", file));
		const out = join(folder, "lit.png");
		const lit = await render([
			sphereScene,
			out,
			...SIZE,
			...sphereRoot(),
			...["--environment", "../env/spot.hdr", "--background", "transparent", "--exposure", "1.5"],
		]);
		expect(lit.code, lit.stderr).toBe(0);
		const image = PNG.sync.read(readFileSync(out));
		expect(image.data[3]).toBe(0); // a corner: the page would show through
		expect(image.data[4 * (48 * 128 + 64) + 3]).toBe(255); // the sphere
		const bad = await render([
			sphereScene,
			join(folder, "bad.png"),
			...SIZE,
			...sphereRoot(),
			"--environment",
			"../env/nan.exr",
		]);
		expect(bad.code, bad.stderr).toBe(4);
		expect(bad.stderr).toMatch(/nan\.exr: .*NaN/);
		expect(readdirSync(folder)).not.toContain("bad.png");
		const outside = await render([
			sphereScene,
			join(folder, "x.png"),
			...SIZE,
			...sphereRoot(),
			"--environment",
			"../../x.hdr",
		]);
		expect(outside.code).toBe(3);
		expect(outside.stderr).toContain("field environment/url");
	});

	it("exits 2 on bad arguments, 0 on --help", async () => {
		for (const args of [
			[],
			[sphereScene],
			[sphereScene, "x.png", "--width", "8"],
			[sphereScene, "x.png", "--nope"],
			[sphereScene, "x.png", "--samples", "0"],
			[sphereScene, "x.png", "--samples", "4097"],
			[sphereScene, "x.png", "--samples", "2.5"],
		]) {
			const result = await render(args);
			expect(result.code, args.join(" ")).toBe(2);
			expect(result.stderr).toMatch(/^render: /);
		}
		const quality = await render([sphereScene, "x.png", "--quality", "ultra"]);
		expect(quality.stderr).toContain("--quality ultra: not a preset; known: full, balanced, fast, lobes");
		const samples = await render([sphereScene, "x.png", "--samples", "0"]);
		expect(samples.stderr).toContain("--samples 0: an integer from 1 to 4096 is needed");
		const help = await render(["--help"]);
		expect(help.code).toBe(0);
		expect(help.stdout).toContain("--samples N");
		for (const code of [0, 2, 3, 4, 5, 6]) expect(help.stdout).toMatch(new RegExp(`^ {2}${code} {2}`, "m"));
		const notHolding = await render([sphereScene, "x.png", "--root", join(folder, "models")]);
		expect(notHolding.code).toBe(2);
		expect(notHolding.stderr).toContain("does not hold the scene file");
	});

	it("exits 5 when Chromium cannot start, leaving no profile folder", async () => {
		const tmp = mkdtempSync(join(folder, "tmp-"));
		const result = await render([sphereScene, join(folder, "nochrome.png"), ...SIZE, ...sphereRoot()], {
			CHROME_PATH: join(folder, "no-such-chromium"),
			TMPDIR: tmp,
		});
		expect(result.code).toBe(5);
		expect(result.stderr).toMatch(/render: Chromium could not start: CHROME_PATH=.*no-such-chromium/);
		expect(readdirSync(tmp)).toEqual([]);
	});

	it("exits 6 when the output cannot be written, leaving no file", async () => {
		const blocker = join(folder, "a-file");
		writeFileSync(blocker, "not a folder");
		const result = await render([sphereScene, join(blocker, "out.png"), ...SIZE, ...sphereRoot()]);
		expect(result.code).toBe(6);
		expect(result.stderr).toMatch(/render: .*out\.png: cannot write into .*a-file \(ENOTDIR\)/);
		const folderOut = join(folder, "is-a-folder.png");
		mkdirSync(folderOut);
		const intoFolder = await render([sphereScene, folderOut, ...SIZE, ...sphereRoot()]);
		expect(intoFolder.code).toBe(6);
		expect(readdirSync(folder).filter((name) => name.endsWith(".tmp"))).toEqual([]);
	});

	describe("files outside the root", () => {
		let secret; // a line no message may quote
		let outside; // folder/outside: beside the roots of these scenes, never served
		beforeAll(() => {
			secret = `TOP-SECRET-${randomBytes(8).toString("hex")}`;
			outside = join(folder, "outside");
			mkdirSync(outside, { recursive: true });
			writeFileSync(join(outside, "passwd"), `${secret}:x:0:0:root:/root:/bin/bash\n`);
		});

		it("exits 3 for a scene whose model URL leaves the root, however encoded, quoting nothing of the file", async () => {
			const own = join(folder, "climbing");
			mkdirSync(own, { recursive: true });
			symlinkSync(join(outside, "passwd"), join(own, "link.glb"));
			for (const url of [
				"../outside/passwd",
				"..%2Foutside%2Fpasswd",
				"%2E%2E%2Foutside%2Fpasswd",
				"%252e%252e%252foutside/passwd",
				"..\\outside\\passwd",
				`${"../".repeat(24)}${outside.slice(1)}/passwd`,
				"link.glb",
			]) {
				const scene = writeScene(join(own, "scene.json"), { models: [{ id: "ball", url }] });
				const result = await render([scene, join(own, "out.png"), ...SIZE]);
				expect(result.code, `${url}: ${result.stderr}`).toBe(3);
				expect(result.stderr).toContain(
					`field models/0/url: ${url} is outside the root ${realpathSync(own)}`,
				);
				expect(result.stderr).not.toContain(secret);
				expect(existsSync(join(own, "out.png"))).toBe(false);
			}
			// The scene of the other tests names ../models: outside its own folder, inside --root.
			const unrooted = await render([sphereScene, join(folder, "unrooted.png"), ...SIZE]);
			expect(unrooted.code).toBe(3);
			expect(unrooted.stderr).toContain("--root names a wider folder");
		});

		/** Renders a scene of buffers/: models/ball.gltf (the sphere) with its buffer at `uri`. */
		async function renderGltf(uri) {
			const own = join(folder, "buffers");
			if (!existsSync(own)) {
				mkdirSync(join(own, "models"), { recursive: true });
				cpSync(join(folder, "materials", "weave"), join(own, "weave"), { recursive: true });
				const { bin } = glbChunks(sphereGlb({ slot: "fabric" }));
				writeFileSync(join(own, "models", "ball.bin"), bin);
				// The secret is a valid buffer: unconfined, it was drawn into the PNG with exit 0.
				const secretBin = Buffer.from(bin);
				secretBin.write(secret, 0, "ascii");
				writeFileSync(join(outside, "secret.bin"), secretBin);
			}
			const { json } = glbChunks(sphereGlb({ slot: "fabric" }));
			json.buffers[0].uri = uri;
			writeFileSync(join(own, "models", "ball.gltf"), JSON.stringify(json));
			const scene = writeScene(join(own, "scene.json"), {
				models: [{ id: "ball", url: "models/ball.gltf" }],
				materials: [{ id: "weave", url: "weave/manifest.json" }],
			});
			const out = join(own, "out.png");
			rmSync(out, { force: true });
			return { ...(await render([scene, out, ...SIZE, "--quiet"])), out };
		}

		it("renders a glTF whose buffer lies inside the root", async () => {
			const result = await renderGltf("ball.bin");
			expect(result.code, result.stderr).toBe(0);
			expect(PNG.sync.read(readFileSync(result.out)).width).toBe(128);
		});

		it.each([
			["../../outside/secret.bin"], // the browser removes the ../ and leaves the prefix
			["%2E%2E%2F%2E%2E%2Foutside%2Fsecret.bin"], // stays under the prefix, decoded here
		])("exits 4 for a glTF whose buffer is %s, outside the root, quoting nothing of it", async (uri) => {
			const result = await renderGltf(uri);
			expect(result.code, result.stderr).toBe(4);
			expect(result.stderr).toMatch(/render: .*scene\.json: .*secret\.bin is outside the root /);
			expect(result.stderr).not.toContain(secret);
			expect(existsSync(result.out)).toBe(false);
		});
	});

	it("leaves no Chromium profile and no output behind when stopped by SIGTERM mid-render", async () => {
		const tmp = mkdtempSync(join(tmpdir(), "spmm-render-sigterm-"));
		const out = join(folder, "interrupted.png");
		let sent = false;
		try {
			// The child's temporary folder is its own, so that what it leaves there can be seen.
			const result = await render(
				[sphereScene, out, ...SIZE, ...sphereRoot(), "--verbose"],
				{ TMPDIR: tmp },
				(text, child) => {
					if (!sent && text.includes("render: loading ")) {
						sent = true; // Chromium is up and the page is loading the scene
						child.kill("SIGTERM");
					}
				},
			);
			expect(sent, result.stderr).toBe(true);
			expect(result.code, result.stderr).toBe(143);
			expect(result.stderr).toContain("interrupted by SIGTERM");
			expect(readdirSync(tmp)).toEqual([]); // no puppeteer_dev_chrome_profile-*, no profile of ours
			expect(existsSync(out)).toBe(false);
			expect(readdirSync(folder).filter((name) => name.endsWith(".tmp"))).toEqual([]);
		} finally {
			rmSync(tmp, { recursive: true, force: true });
		}
	});

	it.skipIf(!existsSync("dist/render.html"))("renders with the built app in dist/ (--dist)", async () => {
		const out = join(folder, "dist.png");
		const result = await render([sphereScene, out, ...SIZE, ...sphereRoot(), "--dist", "--quiet"]);
		expect(result.code, result.stderr).toBe(0);
		expect(PNG.sync.read(readFileSync(out)).height).toBe(96);
	});
});
