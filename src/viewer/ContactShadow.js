import {
	Box3,
	Color,
	DoubleSide,
	MathUtils,
	Mesh,
	MeshBasicMaterial,
	MeshDepthMaterial,
	OrthographicCamera,
	PlaneGeometry,
	ShaderMaterial,
	UniformsUtils,
	Vector3,
	WebGLRenderTarget,
} from "three";
import { FullScreenQuad } from "three/examples/jsm/postprocessing/Pass.js";
import { HorizontalBlurShader } from "three/examples/jsm/shaders/HorizontalBlurShader.js";
import { VerticalBlurShader } from "three/examples/jsm/shaders/VerticalBlurShader.js";

/**
 * The blur's tap spacing at softness 1, as a fraction of the models' xz extent: one texel of
 * model-viewer's softest map (64 texels, Shadow.ts LOG_MIN_RESOLUTION).
 */
const TAP_FRACTION = 1 / 64;
/** Taps each side of the centre in three's blur shaders (9 taps a pass). */
const TAPS = 4;
/** The second blur's spacing over the first's (webgl_shadow_contact: the least that hides its banding). */
const SECOND_BLUR = 0.4;
/** Empty texels kept around the blurred shadow, so that the clamped edge of the map stays 0. */
const PAD_TEXELS = 2;
/**
 * How far below the models' bottom the plane lies, as a fraction of their largest dimension
 * (model-viewer's setOffset): no z-fighting with the soles.
 */
const OFFSET_FRACTION = 1e-3;
/** The least fade height, as a fraction of the largest dimension: flat models still get a shadow. */
const MIN_FADE_FRACTION = 1e-2;
/** model-viewer's DEFAULT_HARD_INTENSITY: a hard shadow, not lightened by a blur, is drawn lighter. */
const HARD_INTENSITY = 0.3;
/** The line of three's depth shader (BasicDepthPacking) that the darkness replaces. */
const DEPTH_LINE = "gl_FragColor = vec4( vec3( 1.0 - fragCoordZ ), opacity );";

const RESOLUTION = Object.freeze({ min: 8, max: 4096 });

/**
 * A soft contact shadow under the models (issue 15), model-viewer's `shadow-intensity` and
 * `shadow-softness` (packages/model-viewer/src/three-components/Shadow.ts) after three's
 * webgl_shadow_contact example. `object` is a horizontal plane, drawn black with alpha = the
 * shadow's darkness × the plane's opacity: over the viewer's transparent clear it leaves rgb 0
 * and alpha = that, so the display darkens the background by it (display.frag.glsl); over
 * opaque pixels it darkens them. Add `object` to the scene (under an untransformed parent: it
 * is placed in world coordinates).
 *
 * `update(renderer, scene, roots)` (when the models change, or after a softness change; not
 * every frame) fits the plane under the roots' world box and renders the darkness: an
 * orthographic camera at the plane looks up, every mesh drawn with a depth-like material
 * (`scene.overrideMaterial`, which also replaces ShaderMaterials such as SPMMMaterial) whose
 * alpha falls linearly from 1 at the plane to 0 at the fade height, the nearest surface
 * winning; then two separable blurs (three's Horizontal/VerticalBlurShader) soften it. Drawing
 * the plane is then one quad a frame with one texture read.
 */
export class ContactShadow {
	#resolution;
	#intensity = 0.5;
	#softness = 1;
	#fitted = false; // the last update found models to shade
	#target;
	#blurTarget;
	#camera = new OrthographicCamera();
	#darkness;
	#horizontal;
	#vertical;
	#spacing = 0; // the blur's tap spacing of the last update, in world units
	#size = new Vector3(); // the plane's x and z extent of the last update

	constructor({ resolution = 512 } = {}) {
		if (!Number.isInteger(resolution) || resolution < RESOLUTION.min || resolution > RESOLUTION.max) {
			throw new Error(
				`ContactShadow: resolution ${resolution} is not a whole number from ${RESOLUTION.min} to ${RESOLUTION.max}`,
			);
		}
		this.#resolution = resolution;
		// RGBA8 as model-viewer's: the darkness is a 0…1 alpha; the depth buffer lets the surface
		// nearest the plane win.
		const options = { depthBuffer: true, generateMipmaps: false };
		this.#target = new WebGLRenderTarget(resolution, resolution, options);
		this.#blurTarget = new WebGLRenderTarget(resolution, resolution, { ...options, depthBuffer: false });
		this.#camera.rotation.x = Math.PI / 2; // looks up (+y); its image's right is +x, its up +z

		const darkness = new MeshDepthMaterial({ side: DoubleSide }); // open sheets (cloth) shade too
		darkness.name = "ContactShadow.darkness";
		darkness.onBeforeCompile = (shader) => {
			if (!shader.fragmentShader.includes(DEPTH_LINE)) {
				throw new Error(
					`ContactShadow: three's depth fragment shader has no line "${DEPTH_LINE}" to replace`,
				);
			}
			// Black, alpha 1 at the plane (near = 0) falling to 0 at the fade height (far):
			// orthographic, so fragCoordZ is the height above the plane over the fade height.
			shader.fragmentShader = shader.fragmentShader.replace(
				DEPTH_LINE,
				"gl_FragColor = vec4( vec3( 0.0 ), ( 1.0 - fragCoordZ ) * opacity );",
			);
		};
		darkness.customProgramCacheKey = () => "ContactShadow.darkness";
		this.#darkness = darkness;
		this.#horizontal = new FullScreenQuad(blurMaterial(HorizontalBlurShader));
		this.#vertical = new FullScreenQuad(blurMaterial(VerticalBlurShader));

		// A unit plane facing up, scaled to the shadow's extent. The map's v runs along +z (the
		// camera's up), the plane's along -z: flip it.
		const geometry = new PlaneGeometry(1, 1).rotateX(-Math.PI / 2);
		const uv = geometry.getAttribute("uv");
		for (let i = 0; i < uv.count; i++) uv.setY(i, 1 - uv.getY(i));
		const material = new MeshBasicMaterial({
			name: "ContactShadow.plane",
			color: 0x000000,
			map: this.#target.texture,
			transparent: true,
			depthWrite: false,
		});
		this.object = new Mesh(geometry, material);
		this.object.name = "ContactShadow";
		this.object.visible = false;
		/** Set by a softness change: the next update() fits the plane and the blur to it. */
		this.needsUpdate = true;
		this.#applyIntensity();
	}

	/** The shadow's strength, 0…1 (0 hides it): the plane's opacity at softness 1. */
	get intensity() {
		return this.#intensity;
	}

	set intensity(value) {
		this.#intensity = checkUnit(value, "intensity");
		this.#applyIntensity();
	}

	/**
	 * 0…1: the blur's radius and the plane's margin (1: about 9 % of the models' extent; 0: a
	 * hard shadow, drawn at 0.3 × the intensity as model-viewer does). Takes effect at the
	 * next update(); the opacity at once.
	 */
	get softness() {
		return this.#softness;
	}

	set softness(value) {
		const softness = checkUnit(value, "softness");
		if (softness === this.#softness) return;
		this.#softness = softness;
		this.needsUpdate = true;
		this.#applyIntensity();
	}

	/** Whether the plane is drawn: there are models to shade and the intensity is above 0. */
	get visible() {
		return this.object.visible;
	}

	/** The shadow map's size in texels, {width, height} (its longer side is the resolution). */
	get mapSize() {
		return { width: this.#target.width, height: this.#target.height };
	}

	/**
	 * Fits the plane under `roots` (the models' Object3Ds) and renders the shadow. Restores the
	 * renderer's render target, clear colour and alpha, autoClear, xr.enabled and
	 * shadowMap.enabled (its needsUpdate stays as it was), and the scene's overrideMaterial and
	 * background. No roots, or a box with no xz extent, hides the plane.
	 * @param {import("three").WebGLRenderer} renderer
	 * @param {import("three").Scene} scene - what the shadow camera draws (the plane is hidden)
	 * @param {Iterable<import("three").Object3D>} roots
	 */
	update(renderer, scene, roots) {
		const box = worldBox(roots, this.object);
		const size = box.getSize(new Vector3());
		const extent = Math.max(size.x, size.z);
		this.needsUpdate = false;
		this.#fitted = !box.isEmpty() && Number.isFinite(extent) && extent > 0;
		if (!this.#fitted) {
			this.#applyIntensity();
			return;
		}
		this.#fit(box, size, extent);
		this.#render(renderer, scene);
		this.#applyIntensity();
	}

	/** Places the plane and the camera under `box` and sizes the map; the blur follows softness. */
	#fit(box, size, extent) {
		const largest = Math.max(size.x, size.y, size.z);
		const offset = OFFSET_FRACTION * largest;
		this.#spacing = this.#softness * TAP_FRACTION * extent;
		const margin = this.#spacing * TAPS * (1 + SECOND_BLUR) + (PAD_TEXELS * extent) / this.#resolution;
		const sx = size.x + 2 * margin;
		const sz = size.z + 2 * margin;
		this.#size.set(sx, 0, sz);
		// Square texels: the longer side gets the resolution.
		const long = Math.max(sx, sz);
		const width = Math.max(1, Math.round((this.#resolution * sx) / long));
		const height = Math.max(1, Math.round((this.#resolution * sz) / long));
		this.#target.setSize(width, height);
		this.#blurTarget.setSize(width, height);

		const center = box.getCenter(new Vector3());
		this.object.position.set(center.x, box.min.y - offset, center.z);
		this.object.scale.set(sx, 1, sz);
		this.object.updateMatrixWorld();
		// model-viewer's far: the shadow fades over the models' height (hard) to half of it (soft).
		const fade = Math.max(MathUtils.lerp(size.y, size.y / 2, this.#softness), MIN_FADE_FRACTION * largest);
		const camera = this.#camera;
		camera.position.copy(this.object.position);
		camera.left = -sx / 2;
		camera.right = sx / 2;
		camera.top = sz / 2;
		camera.bottom = -sz / 2;
		camera.near = 0;
		camera.far = offset + fade;
		camera.updateProjectionMatrix();
		camera.updateMatrixWorld();
	}

	#render(renderer, scene) {
		const saved = {
			target: renderer.getRenderTarget(),
			clearColor: renderer.getClearColor(new Color()),
			clearAlpha: renderer.getClearAlpha(),
			autoClear: renderer.autoClear,
			xr: renderer.xr.enabled,
			shadowMap: renderer.shadowMap.enabled,
			override: scene.overrideMaterial,
			background: scene.background,
			visible: this.object.visible,
		};
		try {
			this.object.visible = false;
			scene.background = null;
			scene.overrideMaterial = this.#darkness;
			renderer.setClearColor(0x000000, 0);
			renderer.autoClear = true;
			renderer.xr.enabled = false; // an offscreen pass, as model-viewer's
			// The lights' shadow maps are not needed here, and a render with them would spend the
			// viewer's shadowMap.needsUpdate (autoUpdate off) on this pass.
			renderer.shadowMap.enabled = false;
			renderer.setRenderTarget(this.#target);
			renderer.render(scene, this.#camera);
			scene.overrideMaterial = saved.override;
			if (this.#spacing > 0) {
				// webgl_shadow_contact: a blur, then one at 0.4 of its radius against its banding.
				this.#blur(renderer, this.#spacing);
				this.#blur(renderer, this.#spacing * SECOND_BLUR);
			}
		} finally {
			this.object.visible = saved.visible;
			scene.background = saved.background;
			scene.overrideMaterial = saved.override;
			renderer.xr.enabled = saved.xr;
			renderer.shadowMap.enabled = saved.shadowMap;
			renderer.autoClear = saved.autoClear;
			renderer.setClearColor(saved.clearColor, saved.clearAlpha);
			renderer.setRenderTarget(saved.target);
		}
	}

	/** One separable blur of the map with taps `spacing` world units apart: map → blur target → map. */
	#blur(renderer, spacing) {
		const horizontal = this.#horizontal.material.uniforms;
		horizontal.tDiffuse.value = this.#target.texture;
		horizontal.h.value = spacing / this.#size.x;
		renderer.setRenderTarget(this.#blurTarget);
		this.#horizontal.render(renderer);
		const vertical = this.#vertical.material.uniforms;
		vertical.tDiffuse.value = this.#blurTarget.texture;
		vertical.v.value = spacing / this.#size.z;
		renderer.setRenderTarget(this.#target);
		this.#vertical.render(renderer);
	}

	#applyIntensity() {
		// model-viewer's setIntensity: lerp(DEFAULT_HARD_INTENSITY, 1, softness²).
		const hardness = MathUtils.lerp(HARD_INTENSITY, 1, this.#softness * this.#softness);
		this.object.material.opacity = this.#intensity * hardness;
		this.object.visible = this.#fitted && this.#intensity > 0;
	}

	/** Frees the map, the blur target, the materials and the geometries. */
	dispose() {
		this.#target.dispose();
		this.#blurTarget.dispose();
		this.#darkness.dispose();
		// Not the quads' geometry: three's Pass.js shares one among all FullScreenQuads (the
		// Accumulator's too).
		this.#horizontal.material.dispose();
		this.#vertical.material.dispose();
		this.object.material.dispose();
		this.object.geometry.dispose();
		this.object.visible = false;
		this.#fitted = false;
	}
}

/** A blur pass of `shader` with uniforms of its own (three's shader objects are shared). */
function blurMaterial(shader) {
	return new ShaderMaterial({
		name: `ContactShadow.${shader.name}`,
		uniforms: UniformsUtils.clone(shader.uniforms),
		vertexShader: shader.vertexShader,
		fragmentShader: shader.fragmentShader,
		depthTest: false,
		depthWrite: false,
	});
}

/**
 * The world box of the vertices under `roots`, leaving out `skip` (the plane, a leaf). Vertex by
 * vertex (Box3.expandByObject's precise path), so that a rotated model's box hugs it and the
 * plane touches its soles; skinned and morphed meshes at their current pose.
 */
function worldBox(roots, skip) {
	if (roots == null || typeof roots[Symbol.iterator] !== "function") {
		throw new Error(`ContactShadow.update: roots ${roots} is not an array of Object3D`);
	}
	const box = new Box3();
	const vertex = new Vector3();
	const part = new Box3();
	let i = 0;
	for (const root of roots) {
		if (!root?.isObject3D) throw new Error(`ContactShadow.update: roots[${i}] is not an Object3D`);
		i++;
		root.updateWorldMatrix(true, true);
		root.traverse((object) => {
			const position = object.geometry?.getAttribute("position");
			if (object === skip || !position) return;
			if (object.isInstancedMesh) {
				if (object.boundingBox === null) object.computeBoundingBox();
				box.union(part.copy(object.boundingBox).applyMatrix4(object.matrixWorld));
				return;
			}
			for (let k = 0; k < position.count; k++) {
				if (object.isMesh) object.getVertexPosition(k, vertex);
				else vertex.fromBufferAttribute(position, k);
				box.expandByPoint(vertex.applyMatrix4(object.matrixWorld));
			}
		});
	}
	return box;
}

function checkUnit(value, name) {
	if (typeof value !== "number" || !(value >= 0 && value <= 1)) {
		throw new Error(`ContactShadow: ${name} ${value} is not a number from 0 to 1`);
	}
	return value;
}
