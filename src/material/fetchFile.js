// The one way the viewer fetches: the loader's manifests and textures, the Viewer's models, the
// scenes of the viewer API and the app. A URL becomes bytes or a JSON document, or an Error that
// names the URL and what went wrong (the HTTP status, a size limit, JSON that does not parse, or a
// request the browser refused without saying why, or a load that was cancelled). Only http(s)
// URLs are fetched (src/material/checkUrlScheme.js); JSON documents are at most MAX_JSON_BYTES.
import { checkUrlScheme } from "./checkUrlScheme.js";
import { MAX_JSON_BYTES } from "./limits.js";

/**
 * How messages name a URL: its path (and query) when it is on the page's own origin, the whole
 * URL otherwise.
 */
export function urlName(url) {
	const parsed = new URL(url, globalThis.location?.href);
	const own = globalThis.location?.origin;
	return own && parsed.origin === own ? `${parsed.pathname}${parsed.search}` : parsed.href;
}

/**
 * The bytes at `url`.
 *
 * @param {string|URL} url
 * @param {{onProgress?: (loaded: number, total: number) => void, maxBytes?: number,
 *   signal?: AbortSignal, fetch?: typeof fetch}} [options] - onProgress: called as bytes arrive
 *   (total is the Content-Length, or the bytes so far when the server sends none); maxBytes: a
 *   larger body fails before (by its Content-Length) or while it downloads (by the bytes read);
 *   signal: cancels the request and the download; fetch: the function to fetch with (the global one)
 * @returns {Promise<ArrayBuffer>}
 */
export async function fetchBytes(
	url,
	{ onProgress, maxBytes = Number.POSITIVE_INFINITY, signal, fetch } = {},
) {
	const name = urlName(url);
	checkUrlScheme(url, name, globalThis.location?.href);
	const cancelled = () => new Error(`${name}: cancelled`);
	if (signal?.aborted) throw cancelled();
	let response;
	try {
		response = await (fetch ?? globalThis.fetch)(url, signal ? { signal } : undefined);
	} catch (error) {
		if (signal?.aborted) throw cancelled();
		// fetch() rejects with a TypeError ("Failed to fetch" in Chromium) whenever the request got no
		// response it may show; the browser keeps the reason from the page.
		if (error?.name !== "TypeError") throw new Error(`${name}: ${error?.message ?? error}`, { cause: error });
		throw new Error(
			`${name}: the request failed (${error.message}); a cross-origin request that the server does ` +
				`not allow (CORS), or one that the page's Content-Security-Policy (connect-src) refuses, is ` +
				`the likely cause, else the server cannot be reached`,
			{ cause: error },
		);
	}
	if (!response.ok) {
		throw new Error(
			`${name}: HTTP ${response.status}${response.statusText ? ` ${response.statusText}` : ""}`,
		);
	}
	// A compressed response's Content-Length counts the bytes on the wire, not the body read here
	// (docs/deploy.md: hosts gzip the models and atlases too): then the size is not known before.
	const encoding = response.headers.get("content-encoding");
	const compressed = Boolean(encoding && encoding !== "identity");
	const declared = Number(response.headers.get("content-length") ?? 0);
	const tooLarge = () => new Error(`${name}: larger than ${maxBytes} bytes`);
	if (declared > maxBytes) throw tooLarge();
	try {
		if (!response.body) {
			const buffer = await response.arrayBuffer();
			if (buffer.byteLength > maxBytes) throw tooLarge();
			onProgress?.(buffer.byteLength, buffer.byteLength);
			return buffer;
		}
		const reader = response.body.getReader();
		const chunks = [];
		let loaded = 0;
		for (;;) {
			const { done, value } = await reader.read();
			if (done) break;
			if (signal?.aborted) {
				await reader.cancel();
				throw cancelled();
			}
			chunks.push(value);
			loaded += value.byteLength;
			if (loaded > maxBytes) {
				await reader.cancel();
				throw tooLarge();
			}
			onProgress?.(loaded, compressed ? loaded : declared || loaded);
		}
		const out = new Uint8Array(loaded);
		let offset = 0;
		for (const chunk of chunks) {
			out.set(chunk, offset);
			offset += chunk.byteLength;
		}
		return out.buffer;
	} catch (error) {
		if (error.message.startsWith(`${name}: `)) throw error;
		if (signal?.aborted) throw cancelled();
		throw new Error(`${name}: the download broke off (${error.message})`, { cause: error });
	}
}

/** The JSON document at `url` (options as fetchBytes; maxBytes MAX_JSON_BYTES unless given). */
export async function fetchJSON(url, options = {}) {
	return parseJSON(await fetchBytes(url, { maxBytes: MAX_JSON_BYTES, ...options }), urlName(url));
}

/** The JSON document in UTF-8 bytes, at most `maxBytes` of them; the Error names `where`. */
export function parseJSON(buffer, where, maxBytes = MAX_JSON_BYTES) {
	if (buffer.byteLength > maxBytes) {
		throw new Error(
			`${where}: ${buffer.byteLength} bytes, more than the ${maxBytes} a JSON document may have`,
		);
	}
	try {
		return JSON.parse(new TextDecoder().decode(buffer));
	} catch (error) {
		throw new Error(`${where}: not valid JSON (${error.message})`, { cause: error });
	}
}
