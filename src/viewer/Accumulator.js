import {
	Color,
	DataUtils,
	FloatType,
	GLSL3,
	HalfFloatType,
	LinearFilter,
	NearestFilter,
	RGBAFormat,
	ShaderMaterial,
	SRGBColorSpace,
	Vector2,
	WebGLRenderTarget,
} from "three";
import { FullScreenQuad } from "three/examples/jsm/postprocessing/Pass.js";
import accumulateShader from "./accumulate.frag.glsl?raw";
import displayShader from "./display.frag.glsl?raw";
import vertexShader from "./fullscreen.vert.glsl?raw";

/**
 * Progressive refinement (issue 13, "Antialiasing and progressive refinement"): each sample
 * renders the scene into a float target (linear radiance, no tone mapping, over a transparent
 * background) and folds it into a running mean kept in two ping-pong float targets; `display()`
 * draws the mean on the canvas with the renderer's tone mapping and sRGB output.
 *
 * The targets are FloatType when the context can render to 32-bit float (EXT_color_buffer_float,
 * which SwiftShader has), else HalfFloatType (EXT_color_buffer_half_float); `type` says which.
 */
export class Accumulator {
	constructor(renderer) {
		this.renderer = renderer;
		const extensions = renderer.extensions;
		this.type = extensions.has("EXT_color_buffer_float") ? "float" : "half";
		const type = this.type === "float" ? FloatType : HalfFloatType;
		// The display reads the mean filtered when the render scale is below 1; 32-bit float
		// textures filter only with OES_texture_float_linear.
		const linear = this.type === "half" || extensions.has("OES_texture_float_linear");
		const options = (filter, depthBuffer) => ({
			type,
			format: RGBAFormat,
			minFilter: filter,
			magFilter: filter,
			generateMipmaps: false,
			depthBuffer,
		});
		this.sampleTarget = new WebGLRenderTarget(1, 1, options(NearestFilter, true));
		this.means = [0, 1].map(
			() => new WebGLRenderTarget(1, 1, options(linear ? LinearFilter : NearestFilter, false)),
		);
		this.current = 0; // the mean holding `count` samples
		this.count = 0;
		this.triangles = 0; // drawn by the last sample
		this.accumulate = new FullScreenQuad(
			new ShaderMaterial({
				name: "Accumulator.accumulate",
				glslVersion: GLSL3,
				vertexShader,
				fragmentShader: accumulateShader,
				uniforms: { previousMean: { value: null }, newSample: { value: null }, sampleCount: { value: 0 } },
				depthTest: false,
				depthWrite: false,
				toneMapped: false,
			}),
		);
		this.show = new FullScreenQuad(
			new ShaderMaterial({
				name: "Accumulator.display",
				glslVersion: GLSL3,
				vertexShader,
				fragmentShader: displayShader,
				uniforms: {
					meanTexture: { value: null },
					outputSize: { value: new Vector2() },
					scaled: { value: false },
					background: { value: new Color() },
					transparent: { value: false },
				},
				depthTest: false,
				depthWrite: false,
				toneMapped: true,
			}),
		);
	}

	get width() {
		return this.sampleTarget.width;
	}

	get height() {
		return this.sampleTarget.height;
	}

	/** The size of the targets in pixels; a change starts the mean again. */
	setSize(width, height) {
		if (width === this.width && height === this.height) return;
		this.sampleTarget.setSize(width, height);
		for (const target of this.means) target.setSize(width, height);
		this.reset();
	}

	/** Starts the mean again: the next sample is sample 0. */
	reset() {
		this.count = 0;
	}

	/**
	 * Renders one sample of `scene` through `camera` (already jittered) and folds it into the
	 * mean; returns the samples in it. A colour background is left out (transparent), so the
	 * mean's alpha is coverage (display.frag.glsl); an environment background (a texture, issue 15)
	 * renders into the sample, in linear radiance, and is tone mapped with the scene.
	 */
	add(scene, camera) {
		const renderer = this.renderer;
		const previousTarget = renderer.getRenderTarget();
		const clearColor = renderer.getClearColor(new Color());
		const clearAlpha = renderer.getClearAlpha();
		const background = scene.background;
		if (!background?.isTexture) scene.background = null;
		renderer.setClearColor(0x000000, 0);
		try {
			renderer.setRenderTarget(this.sampleTarget);
			renderer.render(scene, camera);
			this.triangles = renderer.info.render.triangles; // of the scene, before the passes count theirs
			const next = 1 - this.current;
			const uniforms = this.accumulate.material.uniforms;
			uniforms.previousMean.value = this.means[this.current].texture;
			uniforms.newSample.value = this.sampleTarget.texture;
			uniforms.sampleCount.value = this.count + 1;
			renderer.setRenderTarget(this.means[next]);
			this.accumulate.render(renderer);
			this.current = next;
			this.count++;
		} finally {
			scene.background = background;
			renderer.setClearColor(clearColor, clearAlpha);
			renderer.setRenderTarget(previousTarget);
		}
		return this.count;
	}

	/**
	 * Draws the mean on the canvas over `background` (a three Color, or null for black); with
	 * `transparent`, over nothing: the canvas gets the coverage as alpha (premultiplied, as three's
	 * canvas is), and the page shows through.
	 */
	display(background, { transparent = false } = {}) {
		const renderer = this.renderer;
		const uniforms = this.show.material.uniforms;
		const output = renderer.getDrawingBufferSize(new Vector2());
		uniforms.meanTexture.value = this.means[this.current].texture;
		uniforms.outputSize.value.copy(output);
		uniforms.scaled.value = output.x !== this.width || output.y !== this.height;
		if (background?.isColor) background.getRGB(uniforms.background.value, SRGBColorSpace);
		else uniforms.background.value.setRGB(0, 0, 0);
		uniforms.transparent.value = transparent;
		const previousTarget = renderer.getRenderTarget();
		renderer.setRenderTarget(null);
		this.show.render(renderer);
		renderer.setRenderTarget(previousTarget);
	}

	/** Waits for the GPU to finish the work queued so far (a one-pixel read), so a frame can be timed. */
	finish() {
		const buffer = this.type === "float" ? new Float32Array(4) : new Uint16Array(4);
		this.renderer.readRenderTargetPixels(this.sampleTarget, 0, 0, 1, 1, buffer);
	}

	/**
	 * The mean as {width, height, count, data}: linear radiance premultiplied by coverage, RGBA,
	 * rows from the top (as the picture shows them), a Float32Array.
	 */
	readMean() {
		const { width, height } = this;
		const target = this.means[this.current];
		const raw =
			this.type === "float" ? new Float32Array(width * height * 4) : new Uint16Array(width * height * 4);
		this.renderer.readRenderTargetPixels(target, 0, 0, width, height, raw);
		const data = new Float32Array(width * height * 4);
		const row = width * 4;
		for (let y = 0; y < height; y++) {
			const from = (height - 1 - y) * row; // GL rows start at the bottom
			for (let i = 0; i < row; i++) {
				const v = raw[from + i];
				data[y * row + i] = this.type === "float" ? v : DataUtils.fromHalfFloat(v);
			}
		}
		return { width, height, count: this.count, data };
	}

	dispose() {
		this.sampleTarget.dispose();
		for (const target of this.means) target.dispose();
		this.accumulate.dispose();
		this.accumulate.material.dispose();
		this.show.dispose();
		this.show.material.dispose();
	}
}
