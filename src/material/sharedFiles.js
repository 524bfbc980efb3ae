// Files that materials share by content (issue 16): the direction tables of every material
// measured on one direction set are the same bytes (the demo's five: one 60 kB directions.json),
// so they are fetched and checked once a page, found by their manifest entry's SHA-256 and size.
// An in-flight fetch is shared too; one that fails or is cancelled is forgotten, and a material
// that was waiting for it fetches its own.

const files = new Map(); // `${sha256}:${bytes}` → Promise<ArrayBuffer>, checked against the entry

/** The shared key of a manifest file entry. */
export const sharedKey = (entry) => `${entry.sha256}:${entry.bytes}`;

/**
 * The bytes of `entry`: another material's, when one has fetched the same content (or is fetching
 * it), else what `fetchOwn()` gives (a Promise of the checked bytes), which others may then share.
 * Resolves to {buffer, shared}: shared is true when no request of this caller's went out.
 */
export async function sharedFile(entry, fetchOwn) {
	const key = sharedKey(entry);
	const other = files.get(key);
	if (other) {
		try {
			return { buffer: await other, shared: true };
		} catch {
			// The other load failed or was cancelled: this one fetches its own below.
		}
	}
	const own = fetchOwn();
	files.set(key, own);
	own.catch(() => {
		if (files.get(key) === own) files.delete(key);
	});
	return { buffer: await own, shared: false };
}

/** Forgets every shared file (tests). */
export function clearSharedFiles() {
	files.clear();
}
