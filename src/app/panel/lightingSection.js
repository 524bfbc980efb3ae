import { DEFAULT_ENVIRONMENT_LIGHTS } from "../../material/constants.js";
import { ENVIRONMENT_SAMPLING } from "../../viewer/EnvironmentLighting.js";
import { TONE_MAPPINGS } from "../../viewer/toneMappings.js";
import { el, group, row, section, select, slider } from "./panelElements.js";

const LIGHT_COUNTS = ["4", "8", "16", "32", "64"];
const BACKGROUNDS = ["colour", "environment", "transparent"];

/**
 * Under real light (issue 15; docs/environment.md): the environment (the studio one, none, or an
 * .hdr / .exr file), its intensity, rotation, light count, shadow maps and sampling; the background; exposure
 * and tone mapping; the contact shadow.
 */
export function lightingSection(viewer, { guard }) {
	const node = section("Environment and exposure");
	const settings = () => viewer.environmentSettings ?? {};
	const setEnvironment = guard((change) => viewer.setEnvironment({ ...settings(), ...change }));
	const render = () => {
		node.replaceChildren(node.firstChild); // the summary
		const env = viewer.environmentSettings;
		const file = el("input", {
			type: "file",
			accept: ".hdr,.exr",
			onchange: guard(async (e) => {
				const picked = e.target.files[0];
				if (!picked) return;
				const { url: _url, ...rest } = settings();
				await viewer.setEnvironment(rest, { bytes: await picked.arrayBuffer(), name: picked.name });
				render();
			}),
		});
		const colour = el("input", {
			type: "color",
			value: viewer.background?.startsWith("#") ? viewer.background : "#20242a",
			oninput: (e) => viewer.setBackground(e.target.value),
		});
		const shadow = viewer.getScene().shadow;
		node.append(
			group(
				"environment",
				row(
					"map",
					select(["studio", "none"], env ? "studio" : "none", async (v) => {
						await guard(() => viewer.setEnvironment(v === "none" ? null : {}))();
						render();
					}),
				),
				row("file", file),
				row(
					"intensity",
					slider(0, 4, 0.05, env?.intensity ?? 1, (v) => setEnvironment({ intensity: v })),
				),
				row(
					"rotation",
					slider(-180, 180, 1, env?.rotationDeg ?? 0, (v) => setEnvironment({ rotationDeg: v })),
				),
				row(
					"lights",
					select(LIGHT_COUNTS, String(env?.lights ?? DEFAULT_ENVIRONMENT_LIGHTS), (v) =>
						setEnvironment({ lights: Number(v) }),
					),
				),
				row(
					"shadows",
					select(["0", "1", "2", "4"], String(env?.shadows ?? 0), (v) =>
						setEnvironment({ shadows: Number(v) }),
					),
				),
				row(
					"sampling",
					select(ENVIRONMENT_SAMPLING, env?.sampling ?? "accumulate", (v) => setEnvironment({ sampling: v })),
				),
			),
			group(
				"picture",
				row(
					"background",
					select(
						BACKGROUNDS,
						viewer.background?.startsWith("#") ? "colour" : viewer.background,
						guard((v) => viewer.setBackground(v === "colour" ? colour.value : v)),
					),
				),
				row("colour", colour),
				row(
					"exposure",
					slider(
						0.1,
						4,
						0.05,
						viewer.exposure,
						guard((v) => viewer.setExposure(v)),
					),
				),
				row(
					"tone mapping",
					select(
						Object.keys(TONE_MAPPINGS),
						viewer.toneMapping,
						guard((v) => viewer.setToneMapping(v)),
					),
				),
			),
			group(
				"contact shadow",
				row(
					"intensity",
					slider(
						0,
						1,
						0.05,
						shadow.intensity,
						guard((v) => viewer.setShadow({ intensity: v })),
					),
				),
				row(
					"softness",
					slider(
						0,
						1,
						0.05,
						shadow.softness,
						guard((v) => viewer.setShadow({ softness: v })),
					),
				),
			),
		);
	};
	return { node, render };
}
