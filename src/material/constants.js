import constants from "../../schemas/constants.json" with { type: "json" };

// The constants the viewer shares with the tool and the shaders: schemas/constants.json is the one
// source (tests/unit/constants.test.js fails when a copy drifts from it).

/** The manifest version this viewer reads. */
export const MANIFEST_VERSION = constants.manifestVersion;
/** The direction-set version this viewer reads. */
export const DIRECTIONS_VERSION = constants.directionsVersion;
/** Lobe family names in id order: a family's index is its id in the lobe table and the shaders. */
export const LOBE_FAMILIES = Object.freeze(constants.lobeFamilies.map((f) => f.name));
/** Each family's parameters ({name, min, max}) in the order the lobe table stores them. */
export const LOBE_PARAMETERS = Object.freeze(
	Object.fromEntries(constants.lobeFamilies.map((f) => [f.name, Object.freeze(f.parameters)])),
);
/** Texels per row of the lobe table, texels per lobe, and lobes per row. */
export const LOBE_TABLE_WIDTH = constants.lobeTable.width;
export const TEXELS_PER_LOBE = constants.lobeTable.texelsPerLobe;
export const LOBES_PER_ROW = LOBE_TABLE_WIDTH / TEXELS_PER_LOBE;
/** The most lobes a texel holds, and the shader's lobe loop bound. */
export const MAX_LOBES_PER_TEXEL = constants.maxLobesPerTexel;
/** The most lights a scene holds (the shader's light loop is unrolled up to it). */
export const MAX_LIGHTS = constants.maxLights;
/**
 * The directional lights an environment becomes (median-cut regions, issue 15): the default
 * count and the most a scene may ask for (the shader's environment loop bound).
 */
export const DEFAULT_ENVIRONMENT_LIGHTS = constants.environment.defaultLights;
export const MAX_ENVIRONMENT_LIGHTS = constants.environment.maxLights;
/** The most of an environment's strongest lights that get a shadow map. */
export const MAX_ENVIRONMENT_SHADOWS = constants.environment.maxShadows;
/** Canvas width and height limits, in pixels. */
export const CANVAS_MIN_SIZE = constants.canvas.minSize;
export const CANVAS_MAX_SIZE = constants.canvas.maxSize;
/**
 * Compressed data may decode to at most MAX_EXPANSION times its stored size once it decodes to
 * more than EXPANSION_FLOOR bytes (small levels may be all zeros), in the tool and the viewer.
 */
export const MAX_EXPANSION = constants.expansion.maxRatio;
export const EXPANSION_FLOOR = constants.expansion.floorBytes;
/** The most major / minor of a stochastic filter's footprint (shaders/texel_select.glsl). */
export const MAX_ANISOTROPY = constants.sampling.maxAnisotropy;
/** The most levels a material's prefiltered pyramid holds (issue 13). */
export const MAX_LEVELS = constants.maxLevels;
