import { readFileSync } from "node:fs";
import { join } from "node:path";
import { PNG } from "pngjs";

// How much the relief screenshots of `npm run bench:relief-frame` (issue 14) differ, as numbers
// beside the pictures: the mean absolute difference of two PNGs of the same view, over the
// pixels where either differs from the background (the sample's own pixels), in 8-bit steps
// of the displayed (tone-mapped, sRGB) values, and the share of those pixels that moved by more
// than 8 steps.

function decode(path) {
	return PNG.sync.read(readFileSync(path));
}

/** {mean, changed} of two same-sized PNG files; `background` [r, g, b] 8-bit is left out. */
export function pngDifference(pathA, pathB, background) {
	const a = decode(pathA);
	const b = decode(pathB);
	if (a.width !== b.width || a.height !== b.height)
		throw new Error(`${pathB}: ${b.width}×${b.height}, but ${pathA} is ${a.width}×${a.height}`);
	const isBackground = (d, i) => [0, 1, 2].every((c) => Math.abs(d[i + c] - background[c]) <= 1);
	let sum = 0;
	let n = 0;
	let changed = 0;
	for (let i = 0; i < a.data.length; i += 4) {
		if (isBackground(a.data, i) && isBackground(b.data, i)) continue;
		let d = 0;
		for (let c = 0; c < 3; c++) d += Math.abs(a.data[i + c] - b.data[i + c]);
		d /= 3;
		sum += d;
		n++;
		if (d > 8) changed++;
	}
	return { mean: n ? sum / n : 0, changed: n ? changed / n : 0, pixels: n };
}

/**
 * The differences the report lists, per view: each setting against 0 steps, 32 steps against 8
 * (has the march converged at the default?), and shadowing on against off; `shots` as
 * benchReliefFrame.mjs keeps them ({view, setting, file}), the files in `dir`.
 */
export function screenDifferences(shots, views, dir, background = [0x20, 0x24, 0x2a]) {
	const out = [];
	for (const view of views) {
		const files = Object.fromEntries(
			shots.filter((s) => s.view === view.name).map((s) => [s.setting, s.file]),
		);
		const pairs = [
			["steps8", "steps0"],
			["steps32", "steps0"],
			["steps32", "steps8"],
			["steps8-shadowing", "steps8"],
			["steps32-shadowing", "steps32"],
		];
		for (const [a, b] of pairs) {
			if (!files[a] || !files[b]) continue;
			out.push({
				view: view.name,
				a,
				b,
				...pngDifference(join(dir, files[b]), join(dir, files[a]), background),
			});
		}
	}
	return out;
}
