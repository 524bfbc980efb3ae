import { parseEnvironment, prepareEnvironment } from "../environment/parseEnvironment.js";
import studioUrl from "../environment/studio.hdr?url";
import { fetchBytes, urlName } from "../material/fetchFile.js";

/**
 * The studio environment the viewer ships (issue 15; made by `spmm environment studio`,
 * docs/environment.md): a content-hashed asset of the build, so it needs no network beyond the
 * viewer's own origin.
 */
export const STUDIO_ENVIRONMENT_URL = new URL(studioUrl, globalThis.location?.href ?? "http://localhost/")
	.href;

/** The largest environment file fetched: a float EXR of 8192 × 4096 RGBA is 512 MiB; 256 MiB. */
export const MAX_ENVIRONMENT_BYTES = 256 * 1024 * 1024;

/**
 * Fetches and parses an equirectangular .hdr or .exr (src/environment/parseEnvironment.js):
 * {width, height, data} with rows from the top. Errors name `where` (default: the file's name).
 */
export async function loadEnvironment(url, { signal, where = urlName(url), onProgress } = {}) {
	const bytes =
		url === STUDIO_ENVIRONMENT_URL && url.startsWith("data:")
			? studioBytes(url) // the package build inlines it (npm run build:element)
			: await fetchBytes(url, { signal, onProgress, maxBytes: MAX_ENVIRONMENT_BYTES });
	await prepareEnvironment(bytes); // the EXR decoder, for an .exr
	const start = performance.now();
	const map = parseEnvironment(bytes, where);
	map.parseMs = performance.now() - start;
	return map;
}

/** The bytes of the studio environment inlined as a base64 data: URL (the viewer's own asset). */
function studioBytes(url) {
	const binary = atob(url.slice(url.indexOf(",") + 1));
	const bytes = new Uint8Array(binary.length);
	for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
	return bytes.buffer;
}
