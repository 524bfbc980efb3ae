import { el } from "./panel/panelElements.js";

// The shopper's few buttons over the picture (issue 16: the developer panel covered 77 % of a
// phone's screen): "Reset view", "Fullscreen" (only where the Fullscreen API is), and "Settings",
// which opens and closes the developer panel. Each is at least 44 × 44 CSS pixels (viewer.css)
// and says what it does to a screen reader; the keyboard reaches them with Tab.

const RESET_MS = 600; // the animated move back, where the viewer's setCamera animates (durationMs)

/**
 * The buttons, in a toolbar. `home()`: the camera to go back to ({position, target, fovDeg}, or
 * null before a scene); `panel`: the developer panel's element, or null for no Settings button
 * (the URL's panel=0); `open`: whether it starts open. Returns {node, setPanelOpen(open)}.
 */
export function viewControls(viewer, { home, panel = null, open = false }) {
	const reset = el("button", {
		type: "button",
		className: "app-button",
		text: "Reset view",
		title: "Back to the scene's view",
		onclick: () => {
			const camera = home();
			// Extra fields are ignored by a setCamera that does not animate.
			if (camera) viewer.setCamera({ ...camera, durationMs: RESET_MS });
		},
	});
	const node = el("div", { className: "view-controls" }, reset);
	node.setAttribute("role", "toolbar");
	node.setAttribute("aria-label", "View");

	if (document.fullscreenEnabled) {
		const fullscreen = el("button", {
			type: "button",
			className: "app-button",
			text: "Fullscreen",
			onclick: () => {
				// The page, not the canvas: the controls stay on screen.
				const request = document.fullscreenElement
					? document.exitFullscreen()
					: document.documentElement.requestFullscreen();
				request.catch(() => {}); // refused (not from a user gesture, a policy): nothing changes
			},
		});
		const pressed = () =>
			fullscreen.setAttribute("aria-pressed", String(Boolean(document.fullscreenElement)));
		document.addEventListener("fullscreenchange", pressed);
		pressed();
		node.append(fullscreen);
	}

	let setPanelOpen = () => {};
	if (panel) {
		const settings = el("button", {
			type: "button",
			id: "settings",
			className: "app-button",
			text: "Settings",
			title: "Developer settings",
		});
		settings.setAttribute("aria-controls", panel.id);
		setPanelOpen = (value) => {
			panel.hidden = !value;
			settings.setAttribute("aria-expanded", String(value));
			document.body.dataset.panel = value ? "open" : "closed";
		};
		settings.addEventListener("click", () => setPanelOpen(panel.hidden));
		// Escape closes the open panel and gives the focus back to its button.
		panel.addEventListener("keydown", (event) => {
			if (event.key !== "Escape") return;
			setPanelOpen(false);
			settings.focus();
		});
		setPanelOpen(open);
		node.append(settings);
	}
	return { node, setPanelOpen };
}
