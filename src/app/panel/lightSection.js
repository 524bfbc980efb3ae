import { MAX_LIGHTS } from "../../material/constants.js";
import { anglesFromDirection, directionFromAngles } from "../lightAngles.js";
import { hexFromRgb, rgbFromHex } from "./hexColor.js";
import { checkbox, el, row, section, slider } from "./panelElements.js";

/**
 * The light editor: azimuth, elevation, intensity, colour and shadow map (issue 15) of each light;
 * add and remove.
 */
export function lightSection(viewer) {
	const node = section("Lights");
	const render = () => {
		node.replaceChildren(node.firstChild); // the summary
		viewer.lights.forEach((light, i) => {
			const [azimuth, elevation] = anglesFromDirection(light.direction);
			const update = (change) => {
				const lights = viewer.lights.map((l) => ({ ...l }));
				const [a, e] = anglesFromDirection(lights[i].direction);
				const next = { azimuth: a, elevation: e, ...change };
				lights[i].direction = directionFromAngles(next.azimuth, next.elevation);
				if (change.intensity !== undefined) lights[i].intensity = change.intensity;
				if (change.color) lights[i].color = change.color;
				if (change.castShadow !== undefined) lights[i].castShadow = change.castShadow;
				viewer.setLights(lights);
			};
			node.append(
				el(
					"fieldset",
					{ className: "panel-group" },
					el("legend", { text: `light ${i + 1}` }),
					row(
						"azimuth",
						slider(0, 360, 1, azimuth, (v) => update({ azimuth: v })),
					),
					row(
						"elevation",
						slider(-10, 90, 1, elevation, (v) => update({ elevation: v })),
					),
					row(
						"intensity",
						slider(0, 10, 0.05, light.intensity, (v) => update({ intensity: v })),
					),
					row(
						"colour",
						el("input", {
							type: "color",
							value: hexFromRgb(light.color),
							oninput: (e) => update({ color: rgbFromHex(e.target.value) }),
						}),
					),
					row(
						"shadow",
						checkbox(Boolean(light.castShadow), (v) => update({ castShadow: v })),
					),
					el("button", {
						type: "button",
						text: "remove",
						onclick: () => {
							viewer.setLights(viewer.lights.filter((_, j) => j !== i));
							render();
						},
					}),
				),
			);
		});
		node.append(
			el("button", {
				type: "button",
				text: "add light",
				disabled: viewer.lights.length >= MAX_LIGHTS,
				onclick: () => {
					viewer.setLights([
						...viewer.lights,
						{
							direction: directionFromAngles(40 * viewer.lights.length, 35),
							color: [1, 1, 1],
							intensity: 1.5,
						},
					]);
					render();
				},
			}),
		);
	};
	return { node, render };
}
