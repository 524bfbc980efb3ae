import {
	mkdirSync,
	mkdtempSync,
	readFileSync,
	realpathSync,
	rmSync,
	symlinkSync,
	writeFileSync,
} from "node:fs";
import { createServer, request as httpRequest } from "node:http";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { applyLighting } from "../../scripts/render/applyLighting.js";
import { confinePath, decodeFully, lexicalTarget } from "../../scripts/render/confinePath.js";
import { EXIT } from "../../scripts/render/exitCodes.js";
import { CANVAS, parseRenderArgs, SAMPLING, usage } from "../../scripts/render/renderArgs.js";
import { renderRoot } from "../../scripts/render/renderScene.js";
import { requestVerdict } from "../../scripts/render/requestVerdict.js";
import { sceneAssets } from "../../scripts/render/sceneAssets.js";
import { sceneRoute } from "../../scripts/render/sceneRoute.js";
import { withoutFileText } from "../../scripts/render/withoutFileText.js";

// The parts of npm run render that need no browser (tests/e2e/render.test.js runs the command).

const constants = JSON.parse(readFileSync("schemas/constants.json", "utf8"));

function codeOf(fn) {
	try {
		fn();
	} catch (error) {
		return { code: error.code, message: error.message };
	}
	return { code: EXIT.ok };
}

/** A folder for one describe block: root/ (scenes, models, materials/m, sub) and a secret beside it. */
function tree() {
	const folder = realpathSync(mkdtempSync(join(tmpdir(), "spmm-render-unit-")));
	const root = join(folder, "root");
	for (const dir of ["scenes", "models", "materials/m", "sub"])
		mkdirSync(join(root, dir), { recursive: true });
	writeFileSync(join(root, "models", "a.glb"), "glTF");
	writeFileSync(join(root, "materials", "m", "manifest.json"), "{}");
	writeFileSync(join(root, "sub", "a b.json"), '{"ok":true}');
	writeFileSync(join(folder, "secret.txt"), "SECRET-CONTENTS");
	symlinkSync(join(folder, "secret.txt"), join(root, "link-out.txt"));
	symlinkSync(folder, join(root, "folder-out"));
	symlinkSync(join(root, "models", "a.glb"), join(root, "link-in.glb"));
	return { folder, root };
}

describe("parseRenderArgs", () => {
	it("reads a scene, an output and options", () => {
		const options = parseRenderArgs(["s.json", "o.png", "--width", "64", "--quality", "fast", "--quiet"]);
		expect(options).toMatchObject({ scene: "s.json", out: "o.png", width: 64, quality: "fast", quiet: true });
		expect(options.height).toBeUndefined(); // the scene's canvas, else 600
		expect(options.root).toBeUndefined(); // the scene's folder
		expect(options.timeoutMs).toBe(120_000);
		expect(options.samples).toBeUndefined(); // the scene's samples, else 64
		expect(parseRenderArgs(["s.json", "o.png", "--samples", "16"]).samples).toBe(16);
		expect(parseRenderArgs(["s.json", "o.png", "--root", ".."]).root).toBe("..");
	});

	it("reads the lighting overrides of issue 15 and applies them to a scene", () => {
		const { lighting } = parseRenderArgs([
			"s.json",
			"o.png",
			...["--environment", "env/sky.exr", "--background", "transparent", "--exposure", "1.5"],
			...["--tone-mapping", "aces", "--shadow", "0.4"],
		]);
		expect(lighting).toEqual({
			environment: "env/sky.exr",
			background: "transparent",
			exposure: 1.5,
			toneMapping: "aces",
			shadow: 0.4,
		});
		const v1 = { format: "spmm-scene", version: 1, background: "#000000" };
		expect(applyLighting({ ...v1 }, {})).toEqual(v1);
		expect(applyLighting({ ...v1 }, { exposure: 2 })).toEqual({
			...v1,
			version: 2,
			environment: null,
			exposure: 2,
		});
		const v2 = { version: 2, environment: { url: "a.hdr", intensity: 2 } };
		expect(applyLighting(structuredClone(v2), { environment: "studio" }).environment).toEqual({
			intensity: 2,
		});
		expect(applyLighting(structuredClone(v2), { environment: "none" }).environment).toBeNull();
		expect(applyLighting(structuredClone(v2), { environment: "b.exr", shadow: 0.3 })).toEqual({
			version: 2,
			environment: { url: "b.exr", intensity: 2 },
			shadow: { intensity: 0.3 },
		});
	});

	it("takes its size limits from schemas/constants.json", () => {
		expect(CANVAS).toEqual(constants.canvas);
		const { minSize, maxSize } = constants.canvas;
		expect(parseRenderArgs(["s", "o", "--width", String(minSize)]).width).toBe(minSize);
		expect(parseRenderArgs(["s", "o", "--height", String(maxSize)]).height).toBe(maxSize);
		expect(codeOf(() => parseRenderArgs(["s", "o", "--width", String(maxSize + 1)])).code).toBe(EXIT.usage);
		expect(usage()).toContain(`${minSize}-${maxSize}`);
		expect(SAMPLING).toEqual(constants.sampling);
		expect(parseRenderArgs(["s", "o", "--samples", String(SAMPLING.maxSamples)]).samples).toBe(4096);
		expect(usage()).toContain(`1-${SAMPLING.maxSamples} (default: the scene's samples, else 64)`);
	});

	it("documents every option and exit code in --help", () => {
		for (const option of [
			"--root",
			"--width",
			"--height",
			"--quality",
			"--samples",
			"--dist",
			"--timeout",
			"--quiet",
			"--environment",
			"--background",
			"--exposure",
			"--tone-mapping",
			"--shadow",
		])
			expect(usage()).toContain(option);
		for (const code of [0, 1, 2, 3, 4, 5, 6]) expect(usage()).toMatch(new RegExp(`^ {2}${code} {2}`, "m"));
		expect(usage()).toMatch(/129, 130, 143 {2}interrupted by SIGHUP, SIGINT, SIGTERM/);
	});

	it.each([
		[[], "expected a scene file and an output PNG, got 0"],
		[["s.json", "o.png", "x"], "got 3 arguments"],
		[["s.json", "o.png", "--width", "15"], "--width 15: an integer from 16 to 4096"],
		[["s.json", "o.png", "--height", "12.5"], "--height 12.5: an integer"],
		[["s.json", "o.png", "--quality", "ultra"], "known: full, balanced, fast, lobes"],
		[["s.json", "o.png", "--timeout", "0"], "--timeout 0: a positive number"],
		[["s.json", "o.png", "--samples", "0"], "--samples 0: an integer from 1 to 4096"],
		[["s.json", "o.png", "--samples", "4097"], "--samples 4097: an integer from 1 to 4096"],
		[["s.json", "o.png", "--samples", "1e3"], "--samples 1e3: an integer"],
		[["s.json", "o.png", "--root="], "--root: a folder is needed"],
		[["s.json", "o.png", "--fast"], "Unknown option '--fast'"],
		[["s.json", "o.png", "--exposure", "0"], "--exposure 0: a number from 0.001 to 1000"],
		[["s.json", "o.png", "--exposure", "x"], "--exposure x: a number"],
		[["s.json", "o.png", "--shadow", "1.5"], "--shadow 1.5: a number from 0 to 1"],
		[["s.json", "o.png", "--tone-mapping", "filmic"], "--tone-mapping filmic: not one of neutral, aces, agx"],
		[["s.json", "o.png", "--background", "white"], "--background white: #rrggbb, transparent or environment"],
		[["s.json", "o.png", "--environment="], "--environment: studio, none or a file is needed"],
	])("exits 2 on %j", (argv, message) => {
		const result = codeOf(() => parseRenderArgs(argv));
		expect(result.code).toBe(EXIT.usage);
		expect(result.message).toContain(message);
	});
});

describe("path confinement", () => {
	let folder;
	let root;
	beforeAll(() => ({ folder, root } = tree()));
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	it("decodes percent-escapes until they are stable", () => {
		expect(decodeFully("a%20b")).toBe("a b");
		expect(decodeFully("%2e%2e%2f")).toBe("../");
		expect(decodeFully("%252e%252e%252f")).toBe("../");
		expect(decodeFully("%25252E%25252E")).toBe("..");
		expect(decodeFully("%E0%A4%A")).toBeNull(); // malformed
		expect(decodeFully("%C0%AE")).toBeNull(); // not UTF-8 (an overlong ".")
		expect(decodeFully(`${"%25".repeat(9)}2e`)).toBeNull(); // encoded past the limit
	});

	it.each([
		"../secret.txt",
		"../../secret.txt",
		"sub/../../secret.txt",
		"%2e%2e/secret.txt",
		"%2E%2E%2Fsecret.txt",
		"sub%2F%2E%2E%2F%2E%2E%2Fsecret.txt",
		"%252e%252e%252fsecret.txt",
		"%25252e%25252e/secret.txt",
		"..\\secret.txt",
		"sub\\..\\..\\secret.txt",
		"..%5csecret.txt",
		`${"../".repeat(30)}etc/passwd`,
		`${"..%2F".repeat(30)}etc%2Fpasswd`,
	])("refuses %s as outside the root", (url) => {
		expect(lexicalTarget(root, root, url)).toEqual({ refused: `is outside the root ${root}` });
		expect(confinePath(root, root, url).refused).toBe(`is outside the root ${root}`);
	});

	it.each([
		["/etc/passwd", "absolute path"],
		["%2Fetc%2Fpasswd", "absolute path"],
		["%252Fetc/passwd", "absolute path"],
		["\\etc\\passwd", "absolute path"],
		["/root/.ssh/id_rsa", "absolute path"],
		["file:///etc/passwd", "absolute URL"],
		["file%3A%2F%2F%2Fetc%2Fpasswd", "absolute URL"],
		["C:\\Windows\\win.ini", "absolute URL"],
	])("refuses %s, which decodes to an %s", (url, what) => {
		expect(confinePath(root, root, url).refused).toBe(
			`is outside the root ${root} (it decodes to an ${what})`,
		);
	});

	it("refuses malformed escapes and NUL characters", () => {
		expect(confinePath(root, root, "%E0%A4%A").refused).toBe("is not a valid percent-encoded path");
		expect(confinePath(root, root, "a%00.glb").refused).toBe("holds a NUL character");
	});

	it("resolves symbolic links: one that points outside the root is refused, one inside is followed", () => {
		const throughLink = `is outside the root ${root} (through a symbolic link)`;
		expect(lexicalTarget(root, root, "link-out.txt")).toEqual({ path: join(root, "link-out.txt") });
		expect(confinePath(root, root, "link-out.txt")).toEqual({ refused: throughLink });
		expect(confinePath(root, root, "folder-out/secret.txt")).toEqual({ refused: throughLink });
		expect(confinePath(root, root, "folder-out/no-such-file")).toEqual({ refused: throughLink });
		expect(confinePath(root, root, "link-in.glb")).toEqual({ path: join(root, "models", "a.glb") });
	});

	it("gives the file inside the root, relative to the folder asked from; missing ones as missing", () => {
		const scenes = join(root, "scenes");
		expect(confinePath(root, scenes, "../models/a.glb")).toEqual({ path: join(root, "models", "a.glb") });
		expect(confinePath(root, root, "sub/a%20b.json?v=2#x")).toEqual({ path: join(root, "sub", "a b.json") });
		expect(confinePath(root, root, "sub/./a b.json")).toEqual({ path: join(root, "sub", "a b.json") });
		expect(confinePath(root, root, "models/../sub\\a b.json")).toEqual({
			path: join(root, "sub", "a b.json"),
		});
		expect(confinePath(root, root, "nothing/here.glb")).toEqual({
			missing: true,
			path: join(root, "nothing/here.glb"),
		});
		// A root given through a link is the folder it points to.
		expect(confinePath(join(root, "folder-out", "root"), root, "models/a.glb").path).toBe(
			join(root, "models", "a.glb"),
		);
	});
});

describe("sceneAssets", () => {
	let folder;
	let root;
	beforeAll(() => ({ folder, root } = tree()));
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	const scene = (models, materials, assignments = [{ model: "a", slot: "s", material: "m" }]) => ({
		models: models.map((url, i) => ({ id: i ? `a${i}` : "a", url })),
		materials: materials.map((url, i) => ({ id: i ? `m${i}` : "m", url })),
		assignments,
	});

	it("lists the files the scene loads, with their fields; data: URLs make no request", () => {
		const path = join(root, "scenes", "s.json");
		const assets = sceneAssets(
			scene(["../models/a.glb", "data:model/gltf-binary;base64,AA=="], ["../materials/m/manifest.json"]),
			path,
			root,
		);
		expect(assets).toEqual([
			{ field: "models/0/url", url: "../models/a.glb", path: join(root, "models", "a.glb") },
			{
				field: "materials/0/url",
				url: "../materials/m/manifest.json",
				path: join(root, "materials/m/manifest.json"),
			},
		]);
	});

	it.each([
		["../models/a.glb", "is outside the root"], // the root is the scene's folder
		["..%2Fmodels%2Fa.glb", "is outside the root"],
		["%2e%2e/models/a.glb", "is outside the root"],
		["..\\models\\a.glb", "is outside the root"],
		["%252e%252e%252fmodels/a.glb", "is outside the root"],
	])("refuses %s with exit 3 when the root is the scene's own folder", (url, message) => {
		const scenes = join(root, "scenes");
		const result = codeOf(() => sceneAssets(scene([url], []), join(scenes, "s.json"), scenes));
		expect(result.code).toBe(EXIT.scene);
		expect(result.message).toContain(
			`field models/0/url: ${url} ${message} ${scenes}; --root names a wider folder`,
		);
	});

	it("refuses a model that is a link to outside the root, never reading it", () => {
		const result = codeOf(() =>
			sceneAssets(scene(["../link-out.txt"], []), join(root, "scenes", "s.json"), root),
		);
		expect(result.code).toBe(EXIT.scene);
		expect(result.message).toContain("../link-out.txt is outside the root");
		expect(result.message).not.toContain("SECRET");
	});

	it.each([
		["https://example.com/a.glb", "is an absolute URL"],
		["//example.com/a.glb", "is an absolute URL"],
		["file:///etc/a.glb", "is an absolute URL"],
		["/models/a.glb", "starts with a slash"],
		["\\models\\a.glb", "starts with a slash"],
	])("refuses %s with exit 3", (url, message) => {
		const result = codeOf(() => sceneAssets(scene([url], []), join(root, "scenes", "s.json"), root));
		expect(result.code).toBe(EXIT.scene);
		expect(result.message).toContain(`field models/0/url: ${url} ${message}`);
	});

	it("exits 4 for a file that is not there, unless no assignment uses it", () => {
		const path = join(root, "scenes", "s.json");
		const missing = codeOf(() =>
			sceneAssets(scene(["../models/a.glb"], ["../materials/x/manifest.json"]), path, root),
		);
		expect(missing.code).toBe(EXIT.asset);
		expect(missing.message).toContain("field materials/0/url: ../materials/x/manifest.json not found");
		const unused = scene(["../models/a.glb"], ["../materials/x/manifest.json"], []);
		expect(sceneAssets(unused, path, root)).toHaveLength(1);
		expect(codeOf(() => sceneAssets(scene(["../sub"], []), path, root)).code).toBe(EXIT.asset); // a folder
	});
});

describe("renderRoot", () => {
	let folder;
	let root;
	beforeAll(() => ({ folder, root } = tree()));
	afterAll(() => rmSync(folder, { recursive: true, force: true }));

	it("is the scene's folder, or --root when it holds the scene", () => {
		const path = join(root, "scenes", "s.json");
		expect(renderRoot(path, undefined)).toEqual({
			root: join(root, "scenes"),
			sceneFolder: join(root, "scenes"),
		});
		expect(renderRoot(path, root)).toEqual({ root, sceneFolder: join(root, "scenes") });
		expect(renderRoot(join(root, "folder-out", "root", "s.json"), root).sceneFolder).toBe(root);
	});

	it.each([
		["models", "does not hold the scene file"],
		["nowhere", "not a folder (ENOENT)"],
		["models/a.glb", "not a folder (ENOTDIR)"],
	])("exits 2 for --root %s", (rootOption, message) => {
		const result = codeOf(() => renderRoot(join(root, "scenes", "s.json"), join(root, rootOption)));
		expect(result.code).toBe(EXIT.usage);
		expect(result.message).toContain(message);
	});
});

describe("requestVerdict", () => {
	let folder;
	let root;
	beforeAll(() => ({ folder, root } = tree()));
	afterAll(() => rmSync(folder, { recursive: true, force: true }));
	const origin = "http://127.0.0.1:4321";
	const prefix = "/__scene__/0123";
	const verdict = (url, resourceType = "fetch") =>
		requestVerdict({ url, resourceType }, { origin, prefix, root });

	it("lets the page's code and the root's files through", () => {
		expect(verdict(`${origin}/render.html`, "document")).toEqual({ allow: true });
		expect(verdict(`${origin}/src/render/main.js`, "script")).toEqual({ allow: true });
		expect(verdict(`${origin}${prefix}/models/a.glb`)).toEqual({ allow: true });
		expect(verdict(`${origin}${prefix}/sub/a%20b.json`, "image")).toEqual({ allow: true });
		expect(verdict(`${origin}${prefix}/nothing.bin`)).toEqual({ allow: true }); // the server says 404
		expect(verdict("data:application/octet-stream;base64,AA==")).toEqual({ allow: true });
		expect(verdict("blob:http://127.0.0.1:4321/0-1", "image")).toEqual({ allow: true });
		// The viewer's studio environment (issue 15), from the sources or the build, and nothing beside it.
		expect(verdict(`${origin}/src/environment/studio.hdr`)).toEqual({ allow: true });
		expect(verdict(`${origin}/assets/studio-Bx3_k9aQ.hdr`)).toEqual({ allow: true });
		expect(verdict(`${origin}/src/environment/other.hdr`).refused).toContain("is outside the root");
		expect(verdict(`${origin}/assets/studio-x/../../package.json`).refused).toContain("is outside the root");
	});

	it.each([
		[
			`${prefix}/models/%2E%2E%2F%2E%2E%2Fsecret.txt`,
			"models/%2E%2E%2F%2E%2E%2Fsecret.txt is outside the root",
		],
		[`${prefix}/%252e%252e%252fsecret.txt`, "%252e%252e%252fsecret.txt is outside the root"],
		[`${prefix}/..%5Csecret.txt`, "..%5Csecret.txt is outside the root"],
		[`${prefix}/link-out.txt`, "link-out.txt is outside the root"],
		[`${prefix}/%2Fetc%2Fpasswd`, "%2Fetc%2Fpasswd is outside the root"],
		// "../" segments that climb past the prefix: the browser has already removed them.
		["/etc/passwd", "/etc/passwd is outside the root"],
		["/package.json", "/package.json is outside the root"],
		["/src/render/main.js", "/src/render/main.js is outside the root"],
		["/__scene__/root-2/a.glb", "root-2/a.glb is outside the root"], // one level up: named on disk
	])("refuses a fetch of %s", (path, message) => {
		expect(verdict(`${origin}${path}`).refused).toContain(message);
		expect(verdict(`${origin}${path}`, "image").refused).toContain(message);
	});

	it("names a file one level above the root by where it would be on disk", () => {
		expect(verdict(`${origin}/__scene__/secret.txt`).refused).toBe(
			`${join(folder, "secret.txt")} is outside the root ${root} (its URL climbs above the root)`,
		);
	});

	it("refuses other origins", () => {
		expect(verdict("https://example.com/a.glb").refused).toBe(
			"https://example.com/a.glb: refused (not this renderer's server)",
		);
		expect(verdict("file:///etc/passwd").refused).toContain("not this renderer's server");
	});
});

describe("withoutFileText", () => {
	it("leaves out the file text that V8's JSON errors quote", () => {
		let message;
		try {
			JSON.parse('root:x:0:0:root:/root:/bin/bash "quoted" more text');
		} catch (error) {
			message = `a.json: ${error.message}`;
		}
		expect(message).toContain("root:x:0"); // what V8 says
		const cleaned = withoutFileText(message);
		expect(cleaned).toBe("a.json: unexpected character, not valid JSON (its text not quoted)");
		expect(withoutFileText('"[object Object]" is not valid JSON')).toBe(
			"not valid JSON (its text not quoted)",
		);
		expect(withoutFileText("Unexpected end of JSON input")).toBe("Unexpected end of JSON input");
	});
});

describe("sceneRoute", () => {
	let folder;
	let root;
	let server;
	let port;
	const prefix = "/__scene__/0123";

	beforeAll(async () => {
		({ folder, root } = tree());
		let handle;
		sceneRoute(prefix, root).configureServer({
			middlewares: { use: (_, fn) => (handle = fn) },
		});
		server = createServer((request, response) => {
			if (!request.url.startsWith(`${prefix}/`)) return void response.writeHead(418).end();
			request.url = request.url.slice(prefix.length);
			handle(request, response, () => response.writeHead(405).end());
		});
		await new Promise((done) => server.listen(0, "127.0.0.1", done));
		port = server.address().port;
	});
	afterAll(() => {
		server?.close();
		rmSync(folder, { recursive: true, force: true });
	});

	// node:http sends the path as written: no normalisation of .. as a browser would do.
	const get = (path, method = "GET") =>
		new Promise((done, failed) => {
			const request = httpRequest({ host: "127.0.0.1", port, path: prefix + path, method }, (response) => {
				let body = "";
				response.on("data", (chunk) => {
					body += chunk;
				});
				response.on("end", () => done({ status: response.statusCode, body, headers: response.headers }));
			});
			request.on("error", failed);
			request.end();
		});

	it("serves a file under the root, with its type and length", async () => {
		const response = await get("/sub/a%20b.json");
		expect(response).toMatchObject({ status: 200, body: '{"ok":true}' });
		expect(response.headers["content-type"]).toBe("application/json");
		expect((await get("/sub/a%20b.json", "HEAD")).headers["content-length"]).toBe("11");
		expect((await get("/sub/a%20b.json?v=2")).status).toBe(200);
		expect((await get("/link-in.glb")).body).toBe("glTF");
	});

	it.each([
		"/../secret.txt",
		"/sub/%2e%2e/%2e%2e/secret.txt",
		"/..%2fsecret.txt",
		"/%2E%2E%2Fsecret.txt",
		"/%252e%252e%252fsecret.txt",
		"/..%5csecret.txt",
		"/..\\secret.txt",
		"//etc/passwd",
		"/%2Fetc%2Fpasswd",
		"/link-out.txt",
		"/folder-out/secret.txt",
	])("refuses %s with 403, sending nothing of it", async (path) => {
		const response = await get(path);
		expect(response.status).toBe(403);
		expect(response.body).toBe("");
	});

	it("serves no folders, nothing missing, no malformed paths, only GET and HEAD", async () => {
		expect((await get("/sub")).status).toBe(404);
		expect((await get("/nothing.json")).status).toBe(404);
		expect((await get("/%E0%A4%A")).status).toBe(400);
		expect((await get("/sub/a%20b.json", "POST")).status).toBe(405);
	});
});
