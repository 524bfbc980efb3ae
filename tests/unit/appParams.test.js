import { describe, expect, it } from "vitest";
import { appParams } from "../../src/app/appParams.js";

// The app's URL parameters (docs/app.md): scene (same origin only), width, height, samples, panel.
const HERE = "https://shop.example/viewer/index.html";
const read = (search) => appParams(search, HERE, "/scenes/demo.json");

describe("appParams", () => {
	it("opens the demo, sized to the window, with the panel closed behind its button", () => {
		const p = read("");
		expect(p).toMatchObject({ panel: "closed", refused: null, width: undefined, height: undefined });
		expect(p.scene.href).toBe("https://shop.example/scenes/demo.json");
	});

	it("reads panel=1 as open and panel=0 as no panel at all", () => {
		expect(read("?panel=1").panel).toBe("open");
		expect(read("?panel=0").panel).toBe("none");
		expect(read("?panel=yes").panel).toBe("closed");
	});

	it("takes a scene of the page's own origin, relative to the page", () => {
		expect(read("?scene=scenes/cloth.json").scene.href).toBe("https://shop.example/viewer/scenes/cloth.json");
		expect(read("?scene=/tests/s.json").refused).toBeNull();
	});

	it("refuses a scene of another origin, saying so, and shows the demo", () => {
		const p = read("?scene=https://elsewhere.example/s.json");
		expect(p.scene.href).toBe("https://shop.example/scenes/demo.json");
		expect(p.refused).toBe(
			"scene https://elsewhere.example/s.json: only scenes of this site can be loaded by URL parameter; showing the demo",
		);
	});

	it("keeps width, height and samples within the viewer's limits, ignoring the rest", () => {
		expect(read("?width=256&height=180&samples=16")).toMatchObject({ width: 256, height: 180, samples: 16 });
		expect(read("?width=4&height=99999&samples=0")).toMatchObject({
			width: undefined,
			height: undefined,
			samples: undefined,
		});
		expect(read("?samples=4096").samples).toBe(4096);
		expect(read("?samples=4097").samples).toBeUndefined();
	});
});
