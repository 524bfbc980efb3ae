// The settings the filtering benchmark compares (issue 13's table), as viewer knobs and a sample
// count. "today" is the viewer before issue 13: the level-0 texel under the pixel centre, one
// sample. The reference evaluates the level-0 texel under each sample's exact uv, jittered over
// the pixel (the nearest filter), with many samples.
export const SETTINGS = {
	today: { label: "today (nearest, 1 spp)", knobs: { filter: "nearest", pyramid: false }, samples: 1 },
	stochastic: { label: "stochastic, 1 spp", knobs: { filter: "stochastic", pyramid: false }, samples: 1 },
	pyramid: {
		label: "stochastic + pyramid, 1 spp",
		knobs: { filter: "stochastic", pyramid: true },
		samples: 1,
	},
	nearest64: {
		label: "nearest, accumulated 64 spp (jitter only)",
		knobs: { filter: "nearest", pyramid: false },
		samples: 64,
	},
	acc16: { label: "accumulated 16 spp", knobs: { filter: "stochastic", pyramid: true }, samples: 16 },
	acc64: { label: "accumulated 64 spp", knobs: { filter: "stochastic", pyramid: true }, samples: 64 },
	acc64level0: {
		label: "accumulated 64 spp, level 0 only (pyramid off)",
		knobs: { filter: "stochastic", pyramid: false },
		samples: 64,
	},
};

/** The reference's knobs: nearest texel at each sample's exact uv. */
export const REFERENCE_KNOBS = { filter: "nearest", pyramid: false };

/** The close-up's second reference: bilinear interpolation after shading (issue 13). */
export const BILINEAR_KNOBS = { filter: "bilinear", pyramid: false };
