import { beforeEach, describe, expect, it } from "vitest";
import { clearSharedFiles, sharedFile, sharedKey } from "../../src/material/sharedFiles.js";

// Files shared by content between materials (issue 16; src/material/sharedFiles.js): one fetch for
// every material that lists the same SHA-256 and size, in flight or done; a failed or cancelled
// fetch is forgotten, and whoever waited on it fetches its own.
const entry = (sha = "a".repeat(64), bytes = 4) => ({ path: "directions.json", bytes, sha256: sha });

function counted(result) {
	const fetcher = async () => {
		fetcher.calls++;
		await new Promise((resolve) => setTimeout(resolve, 5));
		if (result instanceof Error) throw result;
		return result;
	};
	fetcher.calls = 0;
	return fetcher;
}

describe("sharedFile", () => {
	beforeEach(() => clearSharedFiles());

	it("fetches the same content once for concurrent and later materials", async () => {
		const buffer = new ArrayBuffer(4);
		const fetcher = counted(buffer);
		const results = await Promise.all([1, 2, 3, 4, 5].map(() => sharedFile(entry(), fetcher)));
		expect(fetcher.calls).toBe(1);
		expect(results.every((r) => r.buffer === buffer)).toBe(true);
		expect(results.filter((r) => !r.shared)).toHaveLength(1);
		expect((await sharedFile(entry(), fetcher)).shared).toBe(true);
		expect(fetcher.calls).toBe(1);
	});

	it("keys by checksum and size: other content is fetched on its own", async () => {
		const fetcher = counted(new ArrayBuffer(4));
		await sharedFile(entry("a".repeat(64)), fetcher);
		await sharedFile(entry("b".repeat(64)), fetcher);
		await sharedFile(entry("a".repeat(64), 5), fetcher);
		expect(fetcher.calls).toBe(3);
		expect(sharedKey(entry())).toBe(`${"a".repeat(64)}:4`);
	});

	it("forgets a failed fetch: one waiting on it fetches its own, and so does the next", async () => {
		const failing = counted(new Error("HTTP 503"));
		const good = counted(new ArrayBuffer(4));
		const first = sharedFile(entry(), failing);
		const second = sharedFile(entry(), good);
		await expect(first).rejects.toThrow("HTTP 503");
		expect((await second).shared).toBe(false);
		expect(good.calls).toBe(1);
		expect((await sharedFile(entry(), counted(new ArrayBuffer(1)))).shared).toBe(true);
	});
});
