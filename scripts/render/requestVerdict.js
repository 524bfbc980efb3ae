import { posix, resolve } from "node:path";
import { confinePath, decodeFully } from "./confinePath.js";

// Which requests of the render page go out. The page's own code (render.html, its modules, their
// styles) comes from the server outside the prefix; everything else it fetches — models,
// materials and whatever they name — must be a file under the prefix that lies inside the root.
// A glTF buffer at "../../../../etc/passwd" is resolved by the browser to /etc/passwd on the
// server (the "../" segments eat the prefix), which is not under the prefix: refused. One at
// "%2E%2E%2Fetc%2Fpasswd" stays under it, and confinePath decodes it: refused.

/** Resource types of the page's own code (puppeteer's names); a scene's files are never these. */
const CODE = new Set(["document", "script", "stylesheet", "font"]);
/**
 * The viewer's own data files, fetched by its code rather than named by a scene: the studio
 * environment (issue 15; src/viewer/loadEnvironment.js), from the sources or, content-hashed,
 * from the build's assets/.
 */
const VIEWER_ASSETS = [/^\/src\/environment\/studio\.hdr$/, /^\/assets\/studio-[A-Za-z0-9_-]+\.hdr$/];

/**
 * @param {{url: string, resourceType: string}} request - as Chromium is about to send it
 * @param {{origin: string, prefix: string, root: string}} server - the renderer's server, the
 *   route of the root folder on it, and that folder
 * @returns {{allow: true} | {refused: string}} refused: the message, naming the URL
 */
export function requestVerdict({ url, resourceType }, { origin, prefix, root }) {
	if (/^(data|blob):/i.test(url)) return { allow: true };
	let parsed;
	try {
		parsed = new URL(url);
	} catch {
		return { refused: `${url}: refused (not a URL)` };
	}
	if (parsed.origin !== origin) return { refused: `${url}: refused (not this renderer's server)` };
	if (parsed.pathname.startsWith(`${prefix}/`)) {
		const rest = parsed.pathname.slice(prefix.length + 1);
		const target = confinePath(root, root, rest);
		return target.refused ? { refused: `${rest} ${target.refused}` } : { allow: true };
	}
	if (CODE.has(resourceType)) return { allow: true };
	if (VIEWER_ASSETS.some((pattern) => pattern.test(parsed.pathname))) return { allow: true };
	// One level above the prefix is the root's parent; above that the browser stops at "/", and
	// how far the URL climbed is lost.
	const parent = `${posix.dirname(prefix)}/`;
	const shown = parsed.pathname.startsWith(parent)
		? resolve(root, "..", decodeFully(parsed.pathname.slice(parent.length)) ?? "")
		: parsed.pathname;
	return { refused: `${shown} is outside the root ${root} (its URL climbs above the root)` };
}
