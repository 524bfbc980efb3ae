import { quantile, spread } from "./analysis.js";

// Drift-corrected timing: every scene is timed in rounds that visit the scenes forwards and
// backwards in turn, so that a slow drift of the machine's load spreads over all of them, and the
// reference scene is timed again after every GROUP scenes: each sample is divided by the mean of
// the reference samples just before and after it, so what the load of other jobs does to a few
// seconds of the run cancels in the ratio. Pure (the frames come from a callback): tested under
// Node (tests/unit/driftCorrection.test.js).

/** Scenes timed between two reference frames. */
export const GROUP = 3;

/** The scenes of one round in the order they are timed, the reference left out. */
export function roundOrder(scenes, reference, round) {
	return (round % 2 ? [...scenes].reverse() : scenes).filter((scene) => scene !== reference);
}

/**
 * Times every scene in `rounds` rounds. `sample(scene)` times one visit and returns
 * {wall, gpu} (gpu NaN without a timer query); each scene gets relWall and relGpu, one
 * drift-corrected ratio a visit. The reference's own ratios are set by rowTimes's caller
 * (referenceRatios).
 * @param {{scenes: object[], reference: object, rounds: number,
 *   sample: (scene: object) => Promise<{wall: number, gpu: number}>, onRound?: (done: number) => void}} job
 */
export async function timeInRounds({ scenes, reference, rounds, sample, onRound = () => {} }) {
	for (const scene of scenes) Object.assign(scene, { relWall: [], relGpu: [] });
	for (let round = 0; round < rounds; round++) {
		const order = roundOrder(scenes, reference, round);
		let before = await sample(reference);
		for (let i = 0; i < order.length; i += GROUP) {
			const group = [];
			for (const scene of order.slice(i, i + GROUP)) group.push([scene, await sample(scene)]);
			const after = await sample(reference);
			for (const [scene, t] of group) {
				scene.relWall.push((2 * t.wall) / (before.wall + after.wall));
				scene.relGpu.push((2 * t.gpu) / (before.gpu + after.gpu));
			}
			before = after;
		}
		onRound(round + 1);
	}
}

/** Each of the reference's samples over their median: its own spread, in the units of the rest. */
export const referenceRatios = (samples) => samples.map((t) => t / quantile(samples, 0.5));

/**
 * One timing method for the whole run: the GPU timer where every scene has results for at
 * least half its frames (a disjoint event drops some), wall time otherwise.
 */
export function timingMethod(scenes, framesEach) {
	return scenes.every((s) => s.gpuMs.length >= Math.ceil(framesEach / 2)) ? "gpu" : "wall";
}

/**
 * A row's timing fields from its scene's samples: the raw samples and their spread, the
 * drift-corrected ratios, and times in ms (the ratios' quantiles times the reference's median
 * `refMs`).
 */
export function rowTimes(scene, method, refMs) {
	const { wallMs, gpuMs, disjoint, coverage, triangles, shadedPerPixel, id } = scene;
	const rel = method === "gpu" ? scene.relGpu : scene.relWall;
	return {
		scene: id,
		wallMs,
		gpuMs,
		disjoint,
		coverage,
		triangles,
		...(shadedPerPixel === undefined ? {} : { shadedPerPixel }),
		wall: spread(wallMs),
		gpu: gpuMs.length ? spread(gpuMs) : null,
		relative: rel,
		timeMs: quantile(rel, 0.5) * refMs,
		p10Ms: quantile(rel, 0.1) * refMs,
		p90Ms: quantile(rel, 0.9) * refMs,
	};
}
