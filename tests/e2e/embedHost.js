// A partner page for tests/e2e/embed.test.js: embeds the viewer (the `viewer` URL parameter, by
// default /embed.html allowing this page's origin) and drives it the way docs/embedding.md says, through
// window.host. Replies come back with their ArrayBuffers as {arrayBuffer: byteLength, base64}, so
// that puppeteer can carry them.
const PROTOCOL = "spmm-viewer";
const params = new URLSearchParams(location.search);
const frame = document.getElementById("viewer");

const received = []; // a summary of every message from the frame, in order
const replies = new Map(); // id → reply
const waiting = new Map(); // id → resolve
let nextId = 1;
let onReady;
const ready = new Promise((resolve) => {
	onReady = resolve;
});

window.addEventListener("message", (event) => {
	if (event.source !== frame.contentWindow) return;
	const { data } = event;
	received.push({
		origin: event.origin,
		type: data?.type,
		version: data?.version,
		event: data?.event,
		id: data?.id,
		detail: data?.detail,
	});
	if (data?.protocol !== PROTOCOL) return;
	if (data.type === "ready") onReady({ origin: event.origin, message: data });
	if (data.type === "reply") {
		replies.set(data.id, data);
		waiting.get(data.id)?.(data);
	}
});

function portable(value) {
	if (value instanceof ArrayBuffer) {
		let binary = "";
		const bytes = new Uint8Array(value);
		for (let i = 0; i < bytes.length; i += 0x8000)
			binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
		return { arrayBuffer: value.byteLength, base64: btoa(binary) };
	}
	if (Array.isArray(value)) return value.map(portable);
	if (value && typeof value === "object") {
		return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, portable(v)]));
	}
	return value;
}

/** The reply to `id`, or null when none comes within `timeoutMs`. */
function reply(id, timeoutMs = 90_000) {
	if (replies.has(id)) return Promise.resolve(portable(replies.get(id)));
	return new Promise((resolve) => {
		const timer = setTimeout(() => resolve(null), timeoutMs);
		waiting.set(id, (data) => {
			clearTimeout(timer);
			resolve(portable(data));
		});
	});
}

window.host = {
	ready,
	received,
	/** Posts anything to the frame; "*" because a test also posts to frames that must ignore it. */
	post(data, transfer = []) {
		frame.contentWindow.postMessage(data, "*", transfer);
	},
	reply,
	/** A command in `version` (1 by default: the tests of version 1 stay as they were; issue 17). */
	async send(command, args, { transfer = [], timeoutMs, version = 1 } = {}) {
		const id = `c${nextId++}`;
		this.post({ protocol: PROTOCOL, version, type: "command", id, command, args }, transfer);
		return reply(id, timeoutMs);
	},
	/**
	 * A sphere of radius 6 cm whose one material slot is "fabric", as GLB bytes, for when the demo
	 * models are missing. Imported only then: a module Vite has not seen before makes it reload the
	 * page while it optimises the new dependency.
	 */
	async sphereGlb() {
		const [{ Mesh, MeshStandardMaterial, SphereGeometry }, { GLTFExporter }] = await Promise.all([
			import("three"),
			import("three/examples/jsm/exporters/GLTFExporter.js"),
		]);
		const mesh = new Mesh(new SphereGeometry(0.06, 48, 24), new MeshStandardMaterial({ name: "fabric" }));
		mesh.position.y = 0.04;
		return new GLTFExporter().parseAsync(mesh, { binary: true });
	},
	portable,
};

// size=WxH: the frame's size in CSS pixels (default 160 × 120, embedHost.html).
const size = /^(\d+)x(\d+)$/.exec(params.get("size") ?? "");
if (size) {
	frame.style.width = `${size[1]}px`;
	frame.style.height = `${size[2]}px`;
}
frame.src = params.get("viewer") ?? `/embed.html?origins=${encodeURIComponent(location.origin)}`;
