import { describe, expect, it } from "vitest";
import {
	createDispatcher,
	MAX_PENDING_PIXELS,
	MAX_PENDING_SCREENSHOTS,
	transferablesOf,
} from "../../src/embed/createDispatcher.js";
import { PROTOCOL, PROTOCOL_VERSION, replyMessage } from "../../src/embed/protocolMessages.js";
import { COMMANDS } from "../../src/embed/validateArgs.js";

// The dispatcher (src/embed/createDispatcher.js): other origins ignored entirely, malformed
// messages answered, commands run one at a time in arrival order, result bytes moved.
const PARENT = "https://cad.example.com";
const command = (name, args, extra = {}) => ({
	protocol: PROTOCOL,
	version: PROTOCOL_VERSION,
	type: "command",
	id: 7,
	command: name,
	args,
	...extra,
});

describe("transferablesOf", () => {
	it("moves the ArrayBuffers of a result", () => {
		const bytes = new ArrayBuffer(8);
		expect(transferablesOf({ mimeType: "image/png", bytes })).toEqual([bytes]);
		expect(transferablesOf(bytes)).toEqual([bytes]);
		expect(transferablesOf({ a: 1 })).toEqual([]);
		expect(transferablesOf(null)).toEqual([]);
	});
});

describe("createDispatcher", () => {
	/** A window that records what is posted to it. */
	function fakeWindow() {
		const posted = [];
		return { posted, postMessage: (message, options) => posted.push({ message, options }) };
	}

	function fakeApi() {
		const calls = [];
		const api = {};
		for (const name of COMMANDS) {
			api[name] = async (args) => {
				calls.push([name, args]);
				if (name === "screenshot") return { mimeType: "image/png", bytes: new ArrayBuffer(4) };
				if (name === "assignMaterial") throw new Error("assignMaterial: no model shoe");
				return { echo: args };
			};
		}
		return { api, calls };
	}

	it("runs a command from an allowed origin and replies to its window at that origin", async () => {
		const { api, calls } = fakeApi();
		const source = fakeWindow();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		const outcome = await dispatcher.handle({
			origin: PARENT,
			source,
			data: command("setCamera", { fovDeg: 40 }),
		});
		expect(outcome.status).toBe("replied");
		expect(calls).toEqual([["setCamera", { fovDeg: 40 }]]);
		expect(source.posted).toEqual([
			{
				message: replyMessage(7, { echo: { fovDeg: 40 } }),
				options: { targetOrigin: PARENT, transfer: [] },
			},
		]);
		expect(dispatcher.commands).toEqual([...COMMANDS]);
	});

	it("never acts on or answers another origin, even a well-formed command", async () => {
		const { api, calls } = fakeApi();
		const source = fakeWindow();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		for (const origin of [
			"https://evil.example",
			"null",
			"https://cad.example.com.evil.example",
			"http://cad.example.com",
		]) {
			const outcome = await dispatcher.handle({ origin, source, data: command("getScene") });
			expect(outcome.status).toBe("ignored");
			await dispatcher.handle({ origin, source, data: command("eval") }); // not even an error reply
		}
		expect(calls).toEqual([]);
		expect(source.posted).toEqual([]);
	});

	it("answers malformed messages that have an id and ignores those that do not", async () => {
		const { api, calls } = fakeApi();
		const source = fakeWindow();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		const send = (data) => dispatcher.handle({ origin: PARENT, source, data });
		expect((await send(command("getScene", {}, { version: 9, id: "v" }))).status).toBe("refused");
		expect((await send(command("eval", {}, { id: "u" }))).status).toBe("refused");
		expect((await send(command("setCamera", { fovDeg: -1 }, { id: "a" }))).status).toBe("refused");
		expect((await send(command("getScene", {}, { id: undefined }))).status).toBe("ignored");
		expect((await send("ping")).status).toBe("ignored");
		expect(calls).toEqual([]);
		expect(source.posted.map((p) => [p.message.id, p.message.ok, p.message.error.code])).toEqual([
			["v", false, "bad-message"],
			["u", false, "unknown-command"],
			["a", false, "bad-args"],
		]);
		for (const { message, options } of source.posted) {
			expect(message).toMatchObject({ protocol: PROTOCOL, version: PROTOCOL_VERSION, type: "reply" });
			expect(options.targetOrigin).toBe(PARENT);
		}
	});

	it("answers each command in its version and tells onCommand who sent it (issue 17)", async () => {
		const { api } = fakeApi();
		const source = fakeWindow();
		const heard = [];
		const dispatcher = createDispatcher({ api, origins: [PARENT], onCommand: (from) => heard.push(from) });
		const send = (data) => dispatcher.handle({ origin: PARENT, source, data });
		await send(command("getScene", {}, { version: 1, id: "one" }));
		await send(command("getScene", {}, { version: 2, id: "two" }));
		await send(command("setCamera", { fovDeg: -1 }, { version: 1, id: "bad" }));
		expect(source.posted.map((p) => [p.message.id, p.message.version])).toEqual([
			["one", 1],
			["two", 2],
			["bad", 1],
		]);
		expect(heard).toEqual([
			{ origin: PARENT, source, version: 1 },
			{ origin: PARENT, source, version: 2 },
		]);
	});

	it("replies failed when the command throws, and moves result bytes", async () => {
		const { api } = fakeApi();
		const source = fakeWindow();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		await dispatcher.handle({
			origin: PARENT,
			source,
			data: command("assignMaterial", { model: "shoe", slot: "upper", material: "denim" }),
		});
		await dispatcher.handle({
			origin: PARENT,
			source,
			data: command("screenshot", { width: 64, height: 64 }),
		});
		const [failed, shot] = source.posted;
		expect(failed.message.error).toEqual({ code: "failed", message: "assignMaterial: no model shoe" });
		expect(shot.message.ok).toBe(true);
		expect(shot.options.transfer).toEqual([shot.message.result.bytes]);
	});

	it("runs commands one at a time, in arrival order", async () => {
		const order = [];
		let release;
		const gate = new Promise((resolve) => {
			release = resolve;
		});
		const api = {
			loadModel: async () => {
				order.push("load start");
				await gate;
				order.push("load end");
				return {};
			},
			assignMaterial: async () => {
				order.push("assign");
				return {};
			},
		};
		const source = fakeWindow();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		expect(dispatcher.commands).toEqual(["loadModel", "assignMaterial"]);
		const first = dispatcher.handle({
			origin: PARENT,
			source,
			data: command("loadModel", { id: "m", url: "m.glb" }, { id: 1 }),
		});
		const second = dispatcher.handle({
			origin: PARENT,
			source,
			data: command("assignMaterial", { model: "m", slot: "s", material: "x" }, { id: 2 }),
		});
		await new Promise((resolve) => setTimeout(resolve, 10));
		expect(order).toEqual(["load start"]);
		release();
		await Promise.all([first, second]);
		expect(order).toEqual(["load start", "load end", "assign"]);
		expect(source.posted.map((p) => p.message.id)).toEqual([1, 2]);
		// A command this api lacks is unknown to it.
		await dispatcher.handle({ origin: PARENT, source, data: command("getStats", {}, { id: 3 }) });
		expect(source.posted[2].message.error.code).toBe("unknown-command");
	});

	it("ignores a message without a window to answer", async () => {
		const { api, calls } = fakeApi();
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		const outcome = await dispatcher.handle({ origin: PARENT, source: null, data: command("getScene") });
		expect(outcome.status).toBe("ignored");
		expect(calls).toEqual([]);
	});
});

describe("the screenshot queue", () => {
	const screenshotCommand = (id, args) => ({
		protocol: PROTOCOL,
		version: PROTOCOL_VERSION,
		type: "command",
		id,
		command: "screenshot",
		args,
	});
	/** An api whose screenshots wait until released, as a long render does. */
	function slowApi() {
		const waiting = [];
		const api = Object.fromEntries(COMMANDS.map((name) => [name, async () => ({})]));
		api.screenshot = () =>
			new Promise((resolve) =>
				waiting.push(() => resolve({ mimeType: "image/png", bytes: new ArrayBuffer(4) })),
			);
		return { api, waiting };
	}
	const errors = (source) =>
		source.posted.filter((p) => !p.message.ok).map((p) => [p.message.id, p.message.error.code]);

	it(`refuses more than ${MAX_PENDING_SCREENSHOTS} waiting screenshots with code busy, at once`, async () => {
		const { api, waiting } = slowApi();
		const posted = [];
		const source = { posted, postMessage: (message) => posted.push({ message }) };
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		const outcomes = [];
		for (let id = 1; id <= MAX_PENDING_SCREENSHOTS + 2; id++) {
			outcomes.push(
				dispatcher.handle({ origin: PARENT, source, data: screenshotCommand(id, { width: 16, height: 16 }) }),
			);
		}
		const refused = await Promise.all(outcomes.slice(MAX_PENDING_SCREENSHOTS));
		expect(refused.map((o) => o.status)).toEqual(["refused", "refused"]);
		expect(errors(source)).toEqual([
			[MAX_PENDING_SCREENSHOTS + 1, "busy"],
			[MAX_PENDING_SCREENSHOTS + 2, "busy"],
		]);
		expect(posted[0].message.error.message).toContain(`the most is ${MAX_PENDING_SCREENSHOTS}`);
		// As they finish, there is room again.
		while (posted.filter((p) => p.message.ok).length < MAX_PENDING_SCREENSHOTS) {
			await new Promise((resolve) => setTimeout(resolve, 5));
			waiting.shift()?.();
		}
		const later = await Promise.race([
			dispatcher.handle({ origin: PARENT, source, data: screenshotCommand(99, {}) }),
			new Promise((resolve) => setTimeout(() => resolve("still waiting"), 50)).then((r) => {
				waiting.shift()?.();
				return r;
			}),
		]);
		expect(later).not.toEqual({ status: "refused", reason: expect.anything() });
	});

	it("refuses a screenshot whose pixels would pass the budget of waiting ones", async () => {
		const { api, waiting } = slowApi();
		const posted = [];
		const source = { posted, postMessage: (message) => posted.push({ message }) };
		const dispatcher = createDispatcher({ api, origins: [PARENT] });
		const side = 4096;
		const shots = [1, 2, 3].map((id) =>
			dispatcher.handle({
				origin: PARENT,
				source,
				data: screenshotCommand(id, { width: side, height: side }),
			}),
		);
		expect(await shots[2]).toMatchObject({ status: "refused" });
		expect(errors(source)).toEqual([[3, "busy"]]);
		expect(MAX_PENDING_PIXELS).toBe(2 * side * side);
		expect(posted[0].message.error.message).toContain(`${MAX_PENDING_PIXELS} allowed`);
		// Other commands are not held to it.
		const stats = dispatcher.handle({
			origin: PARENT,
			source,
			data: { ...screenshotCommand(4), command: "getStats", args: {} },
		});
		while (waiting.length < 1) await new Promise((resolve) => setTimeout(resolve, 5));
		waiting.shift()();
		while (waiting.length < 1) await new Promise((resolve) => setTimeout(resolve, 5));
		waiting.shift()();
		expect(await stats).toEqual({ status: "replied" });
		expect(posted.filter((p) => p.message.ok).map((p) => p.message.id)).toEqual([1, 2, 4]);
	});
});
