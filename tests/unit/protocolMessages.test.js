import { describe, expect, it } from "vitest";
import { ERROR_CODES } from "../../src/embed/ProtocolError.js";
import {
	errorReply,
	eventMessage,
	PROTOCOL,
	PROTOCOL_VERSION,
	parseMessage,
	readyMessage,
	replyMessage,
	VERSION_1_EVENTS,
	VERSION_2_EVENTS,
	VERSIONS,
} from "../../src/embed/protocolMessages.js";
import { COMMANDS } from "../../src/embed/validateArgs.js";

// The message envelope (src/embed/protocolMessages.js): reading commands, answering malformed
// ones with their error code, ignoring what cannot or must not be answered, the outgoing shapes.
const command = (name, args, extra = {}) => ({
	protocol: PROTOCOL,
	version: PROTOCOL_VERSION,
	type: "command",
	id: 7,
	command: name,
	args,
	...extra,
});

describe("parseMessage", () => {
	it("reads a well-formed command", () => {
		expect(parseMessage(command("setQuality", { quality: "fast" }))).toEqual({
			kind: "command",
			id: 7,
			version: 2,
			command: "setQuality",
			args: { quality: "fast" },
		});
		expect(parseMessage({ ...command("getStats"), id: "req-1" })).toMatchObject({
			kind: "command",
			id: "req-1",
		});
	});

	it.each([
		["the wrong protocol", { protocol: "other" }, "bad-message", "protocol"],
		["no protocol", { protocol: undefined }, "bad-message", "protocol"],
		["a future version", { version: 3 }, "bad-message", "field version: 3 is not supported"],
		["a version as text", { version: "1" }, "bad-message", "version"],
		["no version", { version: undefined }, "bad-message", "version: missing"],
		["the wrong type", { type: "cmd" }, "bad-message", "type"],
		["an unknown envelope field", { extra: 1 }, "bad-message", "unknown field extra"],
		["a command that is not text", { command: 3 }, "bad-message", "field command: must be a string"],
		["an unknown command", { command: "eval" }, "unknown-command", "unknown command eval"],
		["bad args", { args: { fovDeg: 0 } }, "bad-args", "setCamera: field fovDeg"],
		["args that are not an object", { args: "fovDeg=30" }, "bad-args", "args must be an object"],
	])("answers %s with an error of its code", (_, change, code, message) => {
		const parsed = parseMessage(command("setCamera", {}, change));
		expect(parsed.kind).toBe("error");
		expect(parsed.id).toBe(7);
		expect(parsed.error.code).toBe(code);
		expect(parsed.error.message).toContain(message);
	});

	it.each([
		["not an object", "hello"],
		["null", null],
		["an array", [1, 2]],
		["a command without id", { ...command("getStats"), id: undefined }],
		["a command with an object id", { ...command("getStats"), id: { x: 1 } }],
		["a command with an empty id", { ...command("getStats"), id: "" }],
		["a command with an overlong id", { ...command("getStats"), id: "x".repeat(129) }],
		["a command with a fractional id", { ...command("getStats"), id: 1.5 }],
		["the wrong protocol without id", { protocol: "webpack", type: "ok" }],
		["a bad command without id", { ...command("eval"), id: undefined }],
		["our own reply", replyMessage(7, {})],
		["our own event", eventMessage("loaded")],
		["our own ready", readyMessage()],
	])("ignores %s", (_, data) => {
		expect(parseMessage(data).kind).toBe("ignore");
	});
});

describe("versions (issue 17)", () => {
	it.each(VERSIONS)("reads commands of version %i and says which", (version) => {
		expect(parseMessage(command("getCamera", {}, { version }))).toMatchObject({ kind: "command", version });
	});

	it("answers a malformed message in its own version, an unknown version in the viewer's", () => {
		const v1 = parseMessage(command("setCamera", { fovDeg: 0 }, { version: 1 }));
		expect(v1).toMatchObject({ kind: "error", version: 1, error: { code: "bad-args" } });
		expect(parseMessage(command("getCamera", {}, { version: 9 }))).toMatchObject({
			kind: "error",
			version: 2,
		});
	});

	it.each([
		["a hotspot without a position", "addHotspot", { id: "a", label: "x" }, "addHotspot: field position"],
		[
			"a hotspot whose label is not text",
			"addHotspot",
			{ id: "a", position: [0, 0, 0], label: 3 },
			"field label",
		],
		["a zero normal", "addHotspot", { id: "a", position: [0, 0, 0], normal: [0, 0, 0] }, "field normal"],
		["an unknown easing", "setCamera", { durationMs: 10, easing: "bounce" }, "setCamera: field easing"],
		["an unknown background", "setBackground", { background: "red" }, "setBackground: field background"],
		["removeModel without an id", "removeModel", {}, "removeModel: field (root)"],
		["a screenshot of 16-bit JPEG", "screenshot", { mimeType: "image/jpeg", bitDepth: 16 }, "field bitDepth"],
		["an unknown file type", "screenshot", { mimeType: "image/gif" }, "screenshot: field mimeType"],
	])("refuses %s with the field named", (_, name, args, message) => {
		const parsed = parseMessage(command(name, args));
		expect(parsed).toMatchObject({ kind: "error", version: 2, error: { code: "bad-args" } });
		expect(parsed.error.message).toContain(message);
	});
});

describe("message shapes", () => {
	it("ready lists the versions it reads and the commands", () => {
		expect(readyMessage()).toEqual({
			protocol: PROTOCOL,
			version: 2,
			type: "ready",
			versions: [1, 2],
			commands: [...COMMANDS],
		});
	});

	it("replies carry the id and either a result or an error with a known code", () => {
		expect(replyMessage("a", { x: 1 }, 1)).toEqual({
			protocol: PROTOCOL,
			version: 1,
			type: "reply",
			id: "a",
			ok: true,
			result: { x: 1 },
		});
		expect(replyMessage(1, undefined).result).toBeNull();
		expect(replyMessage("a", { x: 1 }).version).toBe(2);
		expect(errorReply(1, "bad-args", "no", 1)).toEqual({
			protocol: PROTOCOL,
			version: 1,
			type: "reply",
			id: 1,
			ok: false,
			error: { code: "bad-args", message: "no" },
		});
		expect(errorReply(1, 18, "DOMException").error.code).toBe("failed");
		expect(errorReply(1, "failed", "x".repeat(5000)).error.message).toHaveLength(1000);
		expect(ERROR_CODES).toEqual([
			"bad-message",
			"unknown-command",
			"bad-args",
			"busy",
			"context-lost",
			"failed",
		]);
	});

	it("events have a name and a detail", () => {
		expect(eventMessage("progress", { loaded: 1, total: 2 }, 1)).toEqual({
			protocol: PROTOCOL,
			version: 1,
			type: "event",
			event: "progress",
			detail: { loaded: 1, total: 2 },
		});
		expect(eventMessage("contextlost").detail).toEqual({});
		expect(() => eventMessage("clicked")).toThrow("unknown event");
	});

	it("version 2 events go only in version 2 (issue 17)", () => {
		for (const name of VERSION_2_EVENTS) {
			expect(eventMessage(name, { id: "a" })).toMatchObject({ version: 2, event: name });
			expect(() => eventMessage(name, {}, 1)).toThrow("an event of version 2");
		}
		for (const name of VERSION_1_EVENTS) expect(eventMessage(name, {}, 1).version).toBe(1);
	});
});
