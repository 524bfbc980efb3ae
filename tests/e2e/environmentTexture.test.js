import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { afterAll, beforeAll, describe, expect, it } from "vitest";
import { launchBrowser, openPage } from "./browser.js";

// The orientation of parsed environments on the GPU (issue 15): a map whose texel in direction d
// holds max(d, 0) + 0.05 (written by OpenImageIO as .hdr and .exr, rows from the top, three's
// equirectUv convention), parsed by parseEnvironment and uploaded by environmentTexture, shows
// max(v, 0) + 0.05 to a camera looking along v, as scene.background and through its PMREM. A
// flipped row order would swap ±y; a mirrored azimuth would swap ±z. Bound: 0.03 per channel
// (RGBE's 2⁻⁷, bilinear filtering of a 5.6° texel grid next to a peak, the cube's resampling).
const BOUND = 0.03;
const MAKE = `
import sys
from pathlib import Path
import numpy as np
from spmm.core.studio_environment import texel_directions
from spmm.io.environment_io import write_environment

rgb = np.maximum(texel_directions(32, 64), 0) + 0.05
for suffix in (".hdr", ".exr"):
    write_environment(Path(sys.argv[1], "directions" + suffix), rgb)
`;
const AXES = [
	[1, 0, 0],
	[-1, 0, 0],
	[0, 1, 0],
	[0, -1, 0],
	[0, 0, 1],
	[0, 0, -1],
];
// Off-axis directions well inside a face of three's background cube: SwiftShader interpolates a
// box edge seen head-on by a narrow camera as the box's corner (seen here with a plain
// ShaderMaterial as well), which is no property of the texture.
const unit = (v) => v.map((c) => c / Math.hypot(...v));
const OFF_AXIS = [
	[0.8, 0.45, -0.3],
	[-0.35, 0.85, 0.4],
	[0.4, -0.5, -0.77],
	[-0.6, -0.3, 0.74],
	[-0.8, 0.3, -0.4],
].map(unit);
const s = Math.SQRT1_2;

describe("environments on the GPU: three's equirect lookup of +y reads row 0", () => {
	let browser;
	let page;
	let dir;
	const files = {};
	beforeAll(async () => {
		dir = mkdtempSync(join(tmpdir(), "spmm-env-e2e-"));
		execFileSync(".venv/bin/python", ["-c", MAKE, dir], { env: { ...process.env, PYTHONPATH: "tools" } });
		for (const name of ["directions.hdr", "directions.exr"])
			files[name] = readFileSync(join(dir, name)).toString("base64");
		files["studio.hdr"] = readFileSync("src/environment/studio.hdr").toString("base64");
		browser = await launchBrowser();
		page = await openPage(browser, "/tests/e2e/environmentProbe.html");
		await page.waitForFunction(() => window.environmentProbeReady === true);
	});
	afterAll(async () => {
		await browser?.close();
		rmSync(dir, { recursive: true, force: true });
	});

	it.each([
		["directions.hdr", "background"],
		["directions.exr", "background"],
		["directions.hdr", "pmrem"],
		["directions.exr", "pmrem"],
	])("%s as %s: each direction shows its own colour", async (name, via) => {
		const directions = [...AXES, ...OFF_AXIS];
		const seen = await page.evaluate(
			(b, n, d, v) => window.lookAround(b, n, d, v),
			files[name],
			name,
			directions,
			via,
		);
		directions.forEach((d, i) => {
			const expected = d.map((c) => Math.max(c, 0) + 0.05);
			for (let k = 0; k < 3; k++)
				expect(Math.abs(seen[i][k] - expected[k]), `${d} channel ${k}: ${seen[i]}`).toBeLessThanOrEqual(
					BOUND,
				);
		});
		expect(page.problems).toEqual([]);
	});

	it("studio.hdr: the overhead softbox above, the floor below, the key front-left-up", async () => {
		const e = (35 * Math.PI) / 180;
		const key = [-Math.cos(e) * s, Math.sin(e), Math.cos(e) * s];
		const dirs = [[0, 1, 0], [0, -1, 0], key, [1, 0.2, 0.1]];
		const seen = await page.evaluate(
			(b, d) => window.lookAround(b, "studio.hdr", d, "background"),
			files["studio.hdr"],
			dirs,
		);
		const luminance = seen.map(([r, g, b]) => 0.2126 * r + 0.7152 * g + 0.0722 * b);
		expect(luminance[0]).toBeGreaterThan(10 * luminance[1]);
		expect(luminance[2]).toBeGreaterThan(luminance[0]);
		expect(luminance[2]).toBeGreaterThan(5 * luminance[3]);
		expect(seen[2][0]).toBeGreaterThan(seen[2][2]); // the key is slightly warm
		expect(page.problems).toEqual([]);
	});
});
