import { ACESFilmicToneMapping, AgXToneMapping, NeutralToneMapping } from "three";

/**
 * The tone mappings a scene may name (issue 15; schema field toneMapping) and three's constant for
 * each: Khronos PBR Neutral (the default: it keeps a material's base colour in the mid-tones, what
 * a product page wants), ACES filmic, AgX.
 */
export const TONE_MAPPINGS = Object.freeze({
	neutral: NeutralToneMapping,
	aces: ACESFilmicToneMapping,
	agx: AgXToneMapping,
});
