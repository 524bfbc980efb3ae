import { Loader } from "three";
import { checkFile } from "./checkFile.js";
import { checkMaterial } from "./checkMaterial.js";
import { createTexture } from "./createTexture.js";
import { decodeTexture } from "./decodeTexture.js";
import { directionTables } from "./directionTables.js";
import { directionTexture } from "./directionTexture.js";
import { fetchBytes, fetchJSON, parseJSON, urlName } from "./fetchFile.js";
import { firstTier } from "./firstTier.js";
import { MAX_FILE_BYTES } from "./limits.js";
import { sharedFile } from "./sharedFiles.js";
import { validateManifest } from "./validateManifest.js";
import { viewPointsTexture } from "./viewPoints.js";

/**
 * Loads a packed SPMM material (manifest.json version 2, its textures and direction sets), in
 * the three.js loader style: `load()` fetches (src/material/fetchFile.js) and checks every file's
 * size and SHA-256 (src/material/checkFile.js), `parse()` builds textures from bytes, errors
 * start with the loader's name. Only the files the renderer uses are fetched (not preview.png).
 * three's KTX2Loader is not used: in three r187 it has no integer formats and ignores array
 * layers; the files are read with its ktx-parse instead.
 *
 * Sizes are checked before anything is fetched or decoded (src/material/limits.js): the manifest
 * and direction sets as JSON documents, each file at most the bytes the manifest lists for it.
 * The first file that fails cancels the others' downloads (and so does `signal`), and no
 * progress is reported after it.
 *
 * ```js
 * const asset = await new SPMMLoader().loadAsync("materials/x/manifest.json");
 * ```
 */
export class SPMMLoader extends Loader {
	load(url, onLoad, onProgress, onError) {
		this.loadAsync(url, onProgress).then(onLoad, (error) => {
			if (onError) onError(error);
			else console.error(error);
		});
	}

	/**
	 * @param {string} url
	 * @param {(progress: {loaded: number, total: number}) => void} [onProgress]
	 * @param {{signal?: AbortSignal}} [options]
	 * @returns {Promise<SPMMAsset>}
	 */
	async loadAsync(url, onProgress, { signal } = {}) {
		return this.stream(url, { onProgress, signal, tiers: false }).full;
	}

	/**
	 * Streams a material in two tiers (issue 16; src/material/firstTier.js): `first` resolves with
	 * an asset of what the preset `lobes` reads (no residual), `full` with the whole material once
	 * the residual and LPCA files have come too. The deferred files are requested only when `gate`
	 * (a Promise; default: none) settles, so that a page can fetch every material's first tier
	 * before any residual. A material packed without a residual has one tier: `first` and `full` are
	 * the same asset. With `tiers` false everything is fetched at once and both are the whole asset.
	 * Progress is over the bytes of both tiers. A failure rejects `full` (and `first` if it comes
	 * before the first tier) and cancels every download of the material.
	 *
	 * @param {string} url
	 * @param {{onProgress?: (progress: {loaded: number, total: number}) => void, signal?: AbortSignal,
	 *   gate?: Promise<unknown>, tiers?: boolean}} [options]
	 * @returns {{first: Promise<SPMMAsset>, full: Promise<SPMMAsset>}}
	 */
	stream(url, { onProgress, signal, gate, tiers = true } = {}) {
		let resolveFirst;
		let rejectFirst;
		const first = new Promise((resolve, reject) => {
			resolveFirst = resolve;
			rejectFirst = reject;
		});
		const full = this.#load(url, { onProgress, signal, gate, tiers, onFirst: resolveFirst });
		full.then(resolveFirst, rejectFirst); // one tier, or a failure before the first came
		first.catch(() => {}); // a caller that awaits only `full` leaves no unhandled rejection
		return { first, full };
	}

	async #load(url, { onProgress, signal, gate, tiers, onFirst }) {
		const manifestUrl = new URL(this.manager.resolveURL(this.path + url), globalThis.location?.href);
		const controller = new AbortController();
		const stop = () => controller.abort(signal.reason);
		signal?.addEventListener("abort", stop, { once: true });
		if (signal?.aborted) stop();
		try {
			const where = urlName(manifestUrl);
			const manifest = validateManifest(await fetchJSON(manifestUrl, { signal: controller.signal }), where);
			const needed = neededFiles(manifest);
			const entries = manifest.files.filter((f) => needed.has(f.path));
			for (const path of needed) {
				if (!entries.some((f) => f.path === path)) {
					throw new Error(`${where}: refers to ${path}, absent from field files`);
				}
			}
			for (const entry of entries) {
				if (entry.bytes > MAX_FILE_BYTES) {
					throw new Error(
						`${where}: field files: ${entry.path} has ${entry.bytes} bytes, more than the ${MAX_FILE_BYTES} a file may have`,
					);
				}
			}
			const total = entries.reduce((sum, f) => sum + f.bytes, 0);
			const progress = { loaded: 0, total, fetched: 0 }; // fetched: what this load requested
			// Its size is known from the manifest: said at once, so that a page's one progress figure
			// weighs this material by its bytes from the start (src/viewer/ProgressTracker.js).
			if (onProgress && !controller.signal.aborted) onProgress({ loaded: 0, total });
			const buffers = {};
			const fetchAll = (list) =>
				this.#fetchEntries(list, { manifest, manifestUrl, buffers, progress, controller, onProgress });
			const tier = tiers ? firstTier(manifest) : null;
			if (tier) {
				await fetchAll(entries.filter((f) => !tier.deferred.has(f.path)));
				const preview = await this.parse(tier.manifest, buffers, where);
				preview.fetchedBytes = progress.fetched;
				preview.tier = "first";
				onFirst(preview);
				await gate;
				if (controller.signal.aborted) throw controller.signal.reason;
				await fetchAll(entries.filter((f) => tier.deferred.has(f.path)));
			} else {
				await fetchAll(entries);
			}
			const asset = await this.parse(manifest, buffers, where);
			asset.fetchedBytes = progress.fetched;
			return asset;
		} catch (error) {
			controller.abort(error); // the other downloads stop, and report nothing more
			throw prefixed(error);
		} finally {
			signal?.removeEventListener("abort", stop);
		}
	}

	/** Fetches and checks `entries` into `buffers`, the direction tables shared by content. */
	async #fetchEntries(entries, { manifest, manifestUrl, buffers, progress, controller, onProgress }) {
		const directionFiles = new Set([manifest.directions.light, manifest.directions.view]);
		await Promise.all(
			entries.map(async (entry) => {
				const fileUrl = new URL(entry.path, manifestUrl);
				// Never more than the manifest lists: checkFile refuses any other size anyway.
				const fetchOwn = async () => {
					const buffer = await fetchBytes(fileUrl, { maxBytes: entry.bytes, signal: controller.signal });
					await checkFile(entry, buffer, urlName(fileUrl));
					return buffer;
				};
				try {
					if (directionFiles.has(entry.path)) {
						// The direction tables, shared by content with other materials (issue 16).
						const { buffer, shared } = await sharedFile(entry, fetchOwn);
						buffers[entry.path] = buffer;
						if (!shared) progress.fetched += entry.bytes;
					} else {
						buffers[entry.path] = await fetchOwn();
						progress.fetched += entry.bytes;
					}
				} catch (error) {
					controller.abort(error); // the other downloads stop, and report nothing more
					throw error;
				}
				progress.loaded += entry.bytes;
				if (onProgress && !controller.signal.aborted)
					onProgress({ loaded: progress.loaded, total: progress.total });
			}),
		);
	}

	/**
	 * Builds the GPU resources from a validated manifest and its files' bytes: decodes every
	 * texture (KTX2 or 16-bit PNG, src/material/decodeTexture.js), checks that they fit the manifest and
	 * each other (src/material/checkMaterial.js), then creates the three.js textures.
	 * @param {object} manifest
	 * @param {Record<string, ArrayBuffer>} buffers - file path → bytes
	 * @param {string} where - for messages
	 */
	async parse(manifest, buffers, where = "manifest") {
		try {
			validateManifest(manifest, where);
			for (const path of neededFiles(manifest)) {
				if (!(buffers[path] instanceof ArrayBuffer))
					throw new Error(`${path}: listed in the manifest but not given`);
			}
			const sets = {};
			for (const role of ["light", "view"]) {
				const file = manifest.directions[role];
				sets[role] = directionTables(parseJSON(buffers[file], file), file); // validates too
			}
			const decoded = {};
			for (const [role, spec] of Object.entries(manifest.textures)) {
				decoded[role] = await decodeTexture(spec, buffers[spec.file]);
			}
			checkMaterial(manifest, decoded, sets.light.count, sets.view.count);
			const textures = Object.fromEntries(
				Object.entries(decoded).map(([role, d]) => [role, createTexture(d)]),
			);
			return new SPMMAsset(manifest, textures, sets.light, sets.view);
		} catch (error) {
			throw prefixed(new Error(`${where}: ${error.message}`, { cause: error }));
		}
	}
}

/** A loaded material: its manifest, its atlases and its direction tables as float textures. */
export class SPMMAsset {
	constructor(manifest, textures, light, view) {
		this.manifest = manifest;
		this.fetchedBytes = 0; // what its load requested (not the shared direction tables), both tiers
		this.tier = "full"; // or "first": streamed, its residual still to come (src/material/firstTier.js)
		this.textures = textures;
		this.light = { ...light, texture: directionTexture(light) };
		// The view directions' (x, y) (RG32F): relief method reprojection's spmmViewPoints (issue 14).
		this.view = { ...view, texture: directionTexture(view), pointsTexture: viewPointsTexture(view.points) };
	}

	dispose() {
		for (const t of Object.values(this.textures)) t.dispose();
		for (const set of [this.light, this.view]) set.texture.dispose();
		this.view.pointsTexture.dispose();
	}
}

function neededFiles(manifest) {
	return new Set([
		...Object.values(manifest.textures).map((t) => t.file),
		manifest.directions.light,
		manifest.directions.view,
	]);
}

function prefixed(error) {
	if (error.message.startsWith("SPMMLoader: ")) return error;
	return new Error(`SPMMLoader: ${error.message}`, { cause: error });
}
