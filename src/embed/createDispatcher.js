import { CANVAS_MAX_SIZE } from "../material/constants.js";
import { isArrayBuffer } from "./plainData.js";
import { errorReply, parseMessage, replyMessage } from "./protocolMessages.js";
import { COMMANDS } from "./validateArgs.js";

// The dispatcher of embed.html's postMessage protocol (docs/embedding.md): origin filtering,
// replies, and commands run one at a time. No DOM, so it runs under Node in the unit tests.

/** Screenshots waiting or running at once; one more is refused with code "busy". */
export const MAX_PENDING_SCREENSHOTS = 4;
/**
 * Pixels of the screenshots waiting or running at once: two of the largest (4096², 64 MiB of
 * RGBA each, seconds to render in software); one that would exceed it is refused with "busy".
 */
export const MAX_PENDING_PIXELS = 2 * CANVAS_MAX_SIZE * CANVAS_MAX_SIZE;

/** A macrotask, so that messages already posted reach handle() (and are counted) first. */
const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));

/** The ArrayBuffers of a result (itself or its own values), moved rather than copied to the parent. */
export function transferablesOf(result) {
	if (isArrayBuffer(result)) return [result];
	if (result === null || typeof result !== "object") return [];
	return Object.values(result).filter(isArrayBuffer);
}

/**
 * Answers message events: `handle({origin, data, source})` ignores other origins entirely, replies
 * to malformed messages that have an id, and runs commands on `api` (createViewerApi's shape) one
 * at a time in arrival order, replying to `source` at `origin`. Resolves to what it did:
 * {status: "ignored" | "refused" | "replied", reason?}. Screenshots are queued within
 * MAX_PENDING_SCREENSHOTS and MAX_PENDING_PIXELS; beyond, they are refused at once ("busy"), so
 * the queue (and the reply to whatever follows) stays short.
 *
 * @param {{api: Record<string, Function>, origins: string[],
 *   screenshotPixels?: (args: object) => number,
 *   onCommand?: (from: {origin: string, source: object, version: number}) => void}} options -
 *   origins: allowedOrigins'; screenshotPixels: the pixels a screenshot's args ask for (default:
 *   width × height, the largest canvas for a missing one); onCommand: called for each well-formed
 *   command of an allowed origin, before it runs (embed.html learns the parent's origin and
 *   version from it)
 */
export function createDispatcher({
	api,
	origins,
	onCommand = () => {},
	screenshotPixels = ({ width = CANVAS_MAX_SIZE, height = CANVAS_MAX_SIZE }) => width * height,
}) {
	const allowed = new Set(origins);
	let queue = Promise.resolve();
	const pending = { screenshots: 0, pixels: 0 };
	const send = (source, origin, message, transfer = []) => {
		source.postMessage(message, { targetOrigin: origin, transfer });
	};

	return {
		commands: COMMANDS.filter((name) => typeof api[name] === "function"),
		handle({ origin, data, source }) {
			if (!allowed.has(origin)) return Promise.resolve({ status: "ignored", reason: `origin ${origin}` });
			if (!source || typeof source.postMessage !== "function") {
				return Promise.resolve({ status: "ignored", reason: "no window to reply to" });
			}
			const message = parseMessage(data);
			if (message.kind === "ignore") return Promise.resolve({ status: "ignored", reason: message.reason });
			if (message.kind === "command") onCommand({ origin, source, version: message.version });
			if (message.kind === "error") {
				send(
					source,
					origin,
					errorReply(message.id, message.error.code, message.error.message, message.version),
				);
				return Promise.resolve({ status: "refused", reason: message.error.message });
			}
			if (typeof api[message.command] !== "function") {
				send(
					source,
					origin,
					errorReply(message.id, "unknown-command", `unknown command ${message.command}`, message.version),
				);
				return Promise.resolve({ status: "refused", reason: "not implemented" });
			}
			const pixels = message.command === "screenshot" ? screenshotPixels(message.args) : 0;
			if (message.command === "screenshot") {
				const over =
					pending.screenshots >= MAX_PENDING_SCREENSHOTS
						? `${pending.screenshots} screenshots are waiting, the most is ${MAX_PENDING_SCREENSHOTS}`
						: pending.pixels + pixels > MAX_PENDING_PIXELS
							? `${pending.pixels} pixels of screenshots are waiting; ${pixels} more would pass the ${MAX_PENDING_PIXELS} allowed`
							: null;
				if (over) {
					send(
						source,
						origin,
						errorReply(message.id, "busy", `screenshot: ${over}; ask again after a reply`, message.version),
					);
					return Promise.resolve({ status: "refused", reason: over });
				}
				pending.screenshots++;
				pending.pixels += pixels;
			}
			const run = async () => {
				try {
					if (pixels) await nextTask();
					const result = await api[message.command](message.args);
					send(source, origin, replyMessage(message.id, result, message.version), transferablesOf(result));
				} catch (error) {
					const code = error?.code ?? "failed";
					send(source, origin, errorReply(message.id, code, error?.message ?? error, message.version));
				} finally {
					if (message.command === "screenshot") {
						pending.screenshots--;
						pending.pixels -= pixels;
					}
				}
				return { status: "replied" };
			};
			const done = queue.then(run);
			queue = done;
			return done;
		},
	};
}
