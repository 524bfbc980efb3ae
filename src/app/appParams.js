import constants from "../../schemas/constants.json" with { type: "json" };

// The app's URL parameters (docs/app.md), read once. Pure: no DOM, so tests read them under Node.
//
//   scene=URL         a scene of the page's own origin (else the demo, with a message saying why)
//   width, height     the viewer's CSS size in pixels (the screenshot tests fix it); else the window
//   samples=N         samples per pixel over the scene's (tests stay quick with few)
//   panel=1 | 0       the developer panel open from the start | not even its button (issue 16:
//                     a shopper's page by default, the panel closed behind "Settings")

/** The integer parameter `name` of `params` within [min, max], else undefined. */
function integerParam(params, name, min, max) {
	const value = Number.parseInt(params.get(name) ?? "", 10);
	return Number.isFinite(value) && value >= min && value <= max ? value : undefined;
}

/**
 * The parameters of `search` on the page at `here` (a URL), whose demo scene is `demo`:
 * {width?, height?, samples?, panel: "open" | "closed" | "none", scene: URL, refused: string | null}
 * (`refused`: why the given scene was not taken, shown to the user).
 */
export function appParams(search, here, demo) {
	const params = new URLSearchParams(search);
	const page = new URL(here);
	const given = params.get("scene");
	let scene = new URL(demo, page);
	let refused = null;
	if (given) {
		const url = new URL(given, page);
		if (url.origin === page.origin) scene = url;
		else
			refused = `scene ${given}: only scenes of this site can be loaded by URL parameter; showing the demo`;
	}
	const panel = params.get("panel");
	return {
		width: integerParam(params, "width", constants.canvas.minSize, constants.canvas.maxSize),
		height: integerParam(params, "height", constants.canvas.minSize, constants.canvas.maxSize),
		samples: integerParam(params, "samples", 1, constants.sampling.maxSamples),
		panel: panel === "0" ? "none" : panel === "1" ? "open" : "closed",
		scene,
		refused,
	};
}
