import { ERROR_CODES } from "./ProtocolError.js";
import { isPlainObject } from "./plainData.js";
import { COMMANDS, validateArgs } from "./validateArgs.js";

// The message envelope of embed.html's postMessage protocol (docs/embedding.md, "Messages"): the
// shapes of ready, command, reply and event messages, their ids and the length of error messages.
// No DOM, so it runs under Node in the unit tests.

export const PROTOCOL = "spmm-viewer";
/** The version the viewer speaks (issue 17); it answers commands of every one of VERSIONS. */
export const PROTOCOL_VERSION = 2;
export const VERSIONS = Object.freeze([1, 2]);
/**
 * The viewer's events of version 1, posted to every parent as event messages; "select" is the
 * element's (a click or tap on the view, issue 16), the others the Viewer's.
 */
export const VERSION_1_EVENTS = Object.freeze([
	"progress",
	"loaded",
	"error",
	"contextlost",
	"contextrestored",
	"select",
]);
/**
 * Version 2's events (issue 17): the camera's (camerachange throttled by embed.html) and a click
 * on a hotspot. Posted only to a parent that has not spoken version 1 (a version 1 parent sees
 * what it saw before).
 */
export const VERSION_2_EVENTS = Object.freeze(["camerastart", "camerachange", "camerastop", "hotspotclick"]);
export const EVENTS = Object.freeze([...VERSION_1_EVENTS, ...VERSION_2_EVENTS]);

const MAX_ID_LENGTH = 128; // characters of a string request id
const MAX_MESSAGE_LENGTH = 1000; // characters of an error message in a reply
const ENVELOPE_KEYS = new Set(["protocol", "version", "type", "id", "command", "args"]);
const OUTGOING_TYPES = new Set(["ready", "reply", "event"]);

const validId = (id) =>
	(typeof id === "string" && id.length > 0 && id.length <= MAX_ID_LENGTH) || Number.isSafeInteger(id);

/**
 * Reads one incoming message. Returns {kind: "command", id, version, command, args} for a
 * well-formed command (args checked by validateArgs); {kind: "error", id, version, error} for a
 * malformed one that has a usable id (it gets an error reply, in the message's version when that is
 * one of VERSIONS, else the viewer's); {kind: "ignore", reason} for one that cannot be answered
 * (no id) or is not for us to answer (this protocol's own ready, reply and event messages, so two
 * windows never loop).
 */
export function parseMessage(data) {
	if (!isPlainObject(data)) return { kind: "ignore", reason: "not an object" };
	const id = validId(data.id) ? data.id : undefined;
	if (data.protocol === PROTOCOL && OUTGOING_TYPES.has(data.type)) {
		return { kind: "ignore", reason: `a ${data.type} message` };
	}
	const version = VERSIONS.includes(data.version) ? data.version : PROTOCOL_VERSION;
	const fail = (code, message) =>
		id === undefined
			? { kind: "ignore", reason: message }
			: { kind: "error", id, version, error: { code, message } };
	if (data.protocol !== PROTOCOL) return fail("bad-message", `protocol must be "${PROTOCOL}"`);
	if (!VERSIONS.includes(data.version)) {
		return fail(
			"bad-message",
			`field version: ${JSON.stringify(data.version) ?? "missing"} is not supported; this viewer speaks versions ${VERSIONS.join(" and ")}`,
		);
	}
	if (data.type !== "command") return fail("bad-message", 'field type: must be "command"');
	if (id === undefined) {
		return {
			kind: "ignore",
			reason: `id must be a safe integer or a string of 1 to ${MAX_ID_LENGTH} characters`,
		};
	}
	const extra = Object.keys(data).find((k) => !ENVELOPE_KEYS.has(k));
	if (extra !== undefined) return fail("bad-message", `unknown field ${extra.slice(0, 64)}`);
	if (typeof data.command !== "string") return fail("bad-message", "field command: must be a string");
	try {
		const args = validateArgs(data.command, data.args);
		return { kind: "command", id, version, command: data.command, args };
	} catch (error) {
		return fail(error.code, error.message);
	}
}

/** The ready message: the viewer's version, the versions it reads and its commands. */
export const readyMessage = (commands = COMMANDS) => ({
	protocol: PROTOCOL,
	version: PROTOCOL_VERSION,
	type: "ready",
	versions: [...VERSIONS],
	commands: [...commands],
});

/** A reply, in the version of the command it answers. */
export const replyMessage = (id, result, version = PROTOCOL_VERSION) => ({
	protocol: PROTOCOL,
	version,
	type: "reply",
	id,
	ok: true,
	result: result ?? null,
});

/** A failed reply; a code that is not one of ERROR_CODES becomes "failed". */
export function errorReply(id, code, message, version = PROTOCOL_VERSION) {
	return {
		protocol: PROTOCOL,
		version,
		type: "reply",
		id,
		ok: false,
		error: {
			code: ERROR_CODES.includes(code) ? code : "failed",
			message: String(message ?? "").slice(0, MAX_MESSAGE_LENGTH),
		},
	};
}

/** An event, in `version` (the parent's: embed.html's dispatcher knows it); version 2's need 2. */
export function eventMessage(event, detail = {}, version = PROTOCOL_VERSION) {
	if (!EVENTS.includes(event)) throw new Error(`eventMessage: unknown event ${event}`);
	if (version < 2 && !VERSION_1_EVENTS.includes(event))
		throw new Error(`eventMessage: ${event} is an event of version 2`);
	return { protocol: PROTOCOL, version, type: "event", event, detail };
}
