import {
	DataUtils,
	FloatType,
	HalfFloatType,
	NearestFilter,
	RGBAFormat,
	SRGBColorSpace,
	Vector2,
	WebGLRenderTarget,
} from "three";

/**
 * The display pass of `accumulator` (src/viewer/Accumulator.js: tone mapping, sRGB output, the
 * background) drawn into a float target of the mean's size instead of the 8-bit canvas, and read
 * back: RGBA floats in output colour (0…1), rows from the bottom, premultiplied by coverage when
 * `transparent`. For 16-bit screenshots (issue 17, "Screenshot parity").
 *
 * three applies the renderer's tone mapping and output colour space only when it draws to the
 * canvas or to an XR render target (WebGLPrograms.getParameters, r187); this target says it is
 * one, with an sRGB texture, so the display's own program (the canvas's) draws it unchanged. In
 * WebGLRenderer that flag changes nothing else but multisampled storage, which this target lacks.
 * @param {import("./Accumulator.js").Accumulator} accumulator - holding the converged mean
 * @param {import("three").Color | null} background - scene.background when it is a colour
 * @returns {{width: number, height: number, data: Float32Array}}
 */
export function displayPixels(accumulator, background, { transparent = false } = {}) {
	const { renderer, width, height } = accumulator;
	const half = accumulator.type !== "float";
	const target = new WebGLRenderTarget(width, height, {
		type: half ? HalfFloatType : FloatType,
		format: RGBAFormat,
		minFilter: NearestFilter,
		magFilter: NearestFilter,
		generateMipmaps: false,
		depthBuffer: false,
		colorSpace: SRGBColorSpace,
	});
	target.isXRRenderTarget = true;
	const uniforms = accumulator.show.material.uniforms;
	uniforms.meanTexture.value = accumulator.means[accumulator.current].texture;
	uniforms.outputSize.value.copy(new Vector2(width, height));
	uniforms.scaled.value = false;
	if (background?.isColor) background.getRGB(uniforms.background.value, SRGBColorSpace);
	else uniforms.background.value.setRGB(0, 0, 0);
	uniforms.transparent.value = transparent;
	const previous = renderer.getRenderTarget();
	try {
		renderer.setRenderTarget(target);
		accumulator.show.render(renderer);
		const raw = half ? new Uint16Array(width * height * 4) : new Float32Array(width * height * 4);
		renderer.readRenderTargetPixels(target, 0, 0, width, height, raw);
		return {
			width,
			height,
			data: half ? Float32Array.from(raw, (bits) => DataUtils.fromHalfFloat(bits)) : raw,
		};
	} finally {
		renderer.setRenderTarget(previous);
		target.dispose();
	}
}
