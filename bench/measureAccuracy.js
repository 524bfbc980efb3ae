import { knobBytes, reportLevel } from "./analysis.js";
import { effectiveKnobs } from "./benchPlan.js";

/** The trade rows whose frames are kept as previews in the report. */
const PREVIEWED = ["trade-full", "trade-balanced", "trade-fast", "trade-lobes"];

/**
 * The accuracy study: every trade row rendered into a float target against the raw BTF's image, both
 * at the nearest texel (bench/frame.js, window.benchImage), with the bytes its knobs read and the fit report's PSNR
 * for its level. Sets each trade row's image, knobs, bytes, reportLevel, heldOutPsnrDb and
 * measuredPsnrDb.
 * @param {(name: string, ...args: any[]) => Promise<any>} call - runs a function of the page
 * @returns {Promise<{previews: Object<string, string>, referencePeak: number}>} previews: data URLs
 */
export async function measureAccuracy(call, rows, trade, size) {
	const previews = {};
	const btfRow = rows.find((r) => r.id === "btf-1");
	const ref = await call("benchImage", { ...btfRow.config, size }, { reference: true, preview: true });
	previews["raw BTF"] = ref.preview;
	const packedMaxLobes = trade.manifest.model.maxLobes;
	const levels = trade.report?.levels;
	for (const row of rows.filter((r) => r.study === "trade")) {
		const preview = PREVIEWED.includes(row.id);
		// At the nearest texel, as the raw BTF's image is (bench/btf_raw.frag.glsl): the viewer's
		// default stochastic texel selection would add its own noise to every setting's error
		// (20.5 dB for all of them in the first run after issue 13), hiding what the knobs change.
		const knobs = { ...row.config.knobs, filter: "nearest" };
		const image = await call("benchImage", { ...row.config, knobs, size }, { preview });
		if (image.nonFinite) throw new Error(`bench: ${row.name}: ${image.nonFinite} non-finite pixels`);
		if (preview) previews[row.name] = image.preview;
		delete image.preview;
		row.image = image;
		row.knobs = effectiveKnobs(trade.manifest, row.config.knobs);
		row.bytes = knobBytes(trade.manifest, row.knobs);
		const level = reportLevel(row.knobs, packedMaxLobes);
		row.reportLevel = level;
		row.heldOutPsnrDb = level && levels ? (levels[level]?.held_out.psnr_db ?? null) : null;
		row.measuredPsnrDb = level && levels ? (levels[level]?.measured.psnr_db ?? null) : null;
	}
	// The depth pre-pass must leave the image as it is (bench/DepthPrepass.js): each view's frame
	// with it against the frame without it, to the bit.
	for (const row of rows.filter((r) => r.study === "prepass" && r.config.prepass)) {
		const plain = rows.find(
			(r) => r.study === "prepass" && !r.config.prepass && String(r.config.view) === String(row.config.view),
		);
		await call("benchImage", { ...plain.config, size }, { reference: true });
		const image = await call("benchImage", { ...row.config, size });
		row.image = { rmse: image.rmse, pixels: image.pixels };
		if (image.rmse !== 0)
			throw new Error(`bench: the depth pre-pass changed the image of ${row.name}: RMSE ${image.rmse}`);
	}
	return { previews, referencePeak: ref.peak };
}
