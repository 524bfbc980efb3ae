import { describe, expect, it } from "vitest";
import { allowedOrigins, normalizeOrigin, parentOrigin } from "../../src/embed/allowedOrigins.js";

// The origin policy (src/embed/allowedOrigins.js): the page's own origin, the origins parameter,
// the deployment's meta list capping it, and what is not an http(s) origin dropped.
const PARENT = "https://cad.example.com";

describe("allowed origins", () => {
	const own = "https://viewer.example.com";

	it("is the page's own origin by default", () => {
		expect(allowedOrigins({ own, param: null, meta: null })).toEqual({ origins: [own], rejected: [] });
	});

	it("adds the origins of the URL parameter, normalised", () => {
		const { origins } = allowedOrigins({ own, param: ` ${PARENT}/ , http://localhost:5173`, meta: null });
		expect(origins).toEqual([own, PARENT, "http://localhost:5173"]);
	});

	it("drops what is not an http(s) origin", () => {
		const { origins, rejected } = allowedOrigins({
			own,
			param: "*,null,file:///x,javascript:1,nonsense",
			meta: null,
		});
		expect(origins).toEqual([own]);
		expect(rejected).toEqual(["*", "null", "file:///x", "javascript:1", "nonsense"]);
	});

	it("lets a meta list cap the parameter", () => {
		const meta = `${PARENT}, https://staging.cad.example.com`;
		expect(allowedOrigins({ own, param: null, meta }).origins).toEqual([
			own,
			PARENT,
			"https://staging.cad.example.com",
		]);
		const { origins, rejected } = allowedOrigins({ own, param: `${PARENT},https://evil.example`, meta });
		expect(origins).toContain(PARENT);
		expect(origins).not.toContain("https://evil.example");
		expect(rejected).toEqual(["https://evil.example"]);
	});

	it("normalizes an origin or refuses it", () => {
		expect(normalizeOrigin("HTTPS://CAD.example.com:443/path?q")).toBe(PARENT);
		expect(normalizeOrigin("http://127.0.0.1:8080")).toBe("http://127.0.0.1:8080");
		expect(normalizeOrigin("null")).toBeNull();
		expect(normalizeOrigin("blob:https://cad.example.com/1")).toBeNull();
	});
});

describe("parentOrigin (issue 17: messages to the parent's origin only)", () => {
	const origins = ["https://viewer.example.com", "https://cad.example.com"];
	it("takes the browser's ancestor origin when it is allowed, and only it", () => {
		expect(parentOrigin({ ancestorOrigins: ["https://cad.example.com"], referrer: "", origins })).toBe(
			"https://cad.example.com",
		);
		expect(
			parentOrigin({
				ancestorOrigins: ["https://evil.example"],
				referrer: "https://cad.example.com/",
				origins,
			}),
		).toBeNull();
	});
	it("falls back to the referrer's origin, else knows none", () => {
		expect(
			parentOrigin({ ancestorOrigins: undefined, referrer: "https://cad.example.com/app?x=1", origins }),
		).toBe("https://cad.example.com");
		expect(parentOrigin({ ancestorOrigins: [], referrer: "", origins })).toBeNull();
		expect(parentOrigin({ referrer: "https://other.example/", origins })).toBeNull();
	});
});
