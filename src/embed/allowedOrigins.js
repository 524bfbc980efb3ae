// The origin policy of embed.html (docs/embedding.md, "Allowed origins"): which parent origins may
// drive the viewer. No DOM, so it runs under Node in the unit tests.

/** The origin of an http(s) URL or origin string, or null ("null", "*", paths of other schemes). */
export function normalizeOrigin(text) {
	try {
		const url = new URL(String(text).trim());
		if (url.protocol !== "http:" && url.protocol !== "https:") return null;
		return url.origin;
	} catch {
		return null;
	}
}

const splitList = (text) =>
	String(text ?? "")
		.split(",")
		.map((s) => s.trim())
		.filter(Boolean);

/**
 * The parent origins allowed to drive the viewer. `own` (the page's origin) is always allowed: a
 * page of the same origin can script the frame anyway. `param` (the `origins` URL parameter) adds
 * origins; `meta` (the content of <meta name="spmm-allowed-origins">), when the page has one, is
 * the deployment's list and caps what the parameter may add. Entries that are not http(s) origins
 * are dropped and returned in `rejected`.
 */
export function allowedOrigins({ own, param, meta }) {
	const rejected = [];
	const parse = (list) =>
		splitList(list).flatMap((entry) => {
			const origin = normalizeOrigin(entry);
			if (origin === null) rejected.push(entry);
			return origin === null ? [] : [origin];
		});
	const fromMeta = meta == null ? null : new Set(parse(meta));
	const origins = new Set([normalizeOrigin(own)].filter(Boolean));
	for (const origin of fromMeta ?? []) origins.add(origin);
	for (const origin of parse(param)) {
		if (fromMeta === null || fromMeta.has(origin)) origins.add(origin);
		else rejected.push(origin);
	}
	return { origins: [...origins], rejected };
}

/**
 * The origin to post the viewer's own messages (ready, events) to: its parent's, when that is
 * allowed; null while it is not known (issue 17: posting to every allowed origin put a console
 * warning on the host for each origin that was not its own). The browser's word first
 * (`location.ancestorOrigins[0]`, Chromium and Safari): then only it. Else (Firefox) the
 * referrer's origin, which is the parent's when the parent set the frame's src (the default
 * referrer policy keeps the origin). Else null, and embed.html learns it from the parent's first
 * command (its replies go to the sender's origin anyway).
 */
export function parentOrigin({ ancestorOrigins, referrer, origins }) {
	const allowed = new Set(origins);
	const known = (text) => {
		const origin = normalizeOrigin(text);
		return origin !== null && allowed.has(origin) ? origin : null;
	};
	if (ancestorOrigins && ancestorOrigins.length > 0) return known(ancestorOrigins[0]);
	return referrer ? known(referrer) : null;
}
