// Runs in the page before any of its scripts (puppeteer's evaluateOnNewDocument; bench/loading):
// when the app puts its Viewer on window.spmmViewer, the hook records the load's milestones on
// the page's clock (performance.now(): milliseconds from the navigation's start), and turns
// streaming off when the run is the one-tier baseline. Self-contained: it is sent as source.
export function installLoadHooks(streaming) {
	const log = {
		progress: [],
		firstReal: null,
		fullQuality: null,
		converged: null,
		preview: null,
		loaded: null,
	};
	window.loadLog = log;
	let viewer;
	Object.defineProperty(window, "spmmViewer", {
		configurable: true,
		get: () => viewer,
		set(value) {
			viewer = value;
			if (!streaming) value.streaming = false;
			let phase = "start";
			value.addEventListener("preview", () => {
				phase = "preview";
				log.preview = performance.now();
			});
			value.addEventListener("loaded", () => {
				phase = "loaded";
				log.loaded = performance.now();
			});
			value.addEventListener("render", ({ detail }) => {
				const now = performance.now();
				if (phase !== "start" && log.firstReal === null) log.firstReal = now;
				if (phase === "loaded" && log.fullQuality === null) log.fullQuality = now;
				if (phase === "loaded" && detail.mode === "converged" && log.converged === null) log.converged = now;
			});
			value.addEventListener("progress", ({ detail }) => log.progress.push(detail.totalProgress));
		},
	});
}
