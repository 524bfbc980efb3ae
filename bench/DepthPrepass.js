import { GLSL3, ShaderMaterial } from "three";
import vertexShader from "./depthPrepass.vert.glsl?raw";

/**
 * A depth pre-pass against overdraw (issue 18's candidate cut, measured by `npm run bench` on the
 * demo's shoe; not in the viewer, where it gained nothing: docs/benchmarks.md): the SPMM meshes of a scene are drawn depth-only
 * first, so that the SPMM pass that follows (three's default depth test, less-or-equal) shades
 * each pixel's front surface once: a fragment behind it fails the early depth test instead of
 * running the whole SPMM shader (the shoe's lining behind its upper, a sole behind a toe cap).
 * Only SPMM meshes take part: the rest of the scene (the contact shadow's plane, an environment
 * background) is drawn by the main pass alone, as before.
 *
 * The depth written here must equal the SPMM pass's to the bit, or a surface would fail its own
 * test: depthPrepass.vert.glsl computes gl_Position with spmm.vert.glsl's expression
 * (projectionMatrix * (viewMatrix * (modelMatrix * p))), and both declare it invariant
 * (GLSL ES 3.00, section 4.6.1). three's own depth material multiplies by modelViewMatrix
 * instead, which rounds differently.
 */
export class DepthPrepass {
	constructor() {
		this.material = new ShaderMaterial({ glslVersion: GLSL3, vertexShader, fragmentShader: FRAGMENT });
		this.material.colorWrite = false;
		this.hidden = [];
	}

	/**
	 * Clears the current target and draws the depth of `scene`'s visible SPMM meshes through
	 * `camera`, leaving the colour untouched; the caller then renders the scene with
	 * `renderer.autoClear` off (renderScene below does both).
	 */
	render(renderer, scene, camera) {
		const hidden = this.hidden;
		hidden.length = 0;
		scene.traverseVisible((o) => {
			if ((o.isMesh || o.isLine || o.isPoints || o.isSprite) && !(o.isMesh && isSPMM(o.material)))
				hidden.push(o);
		});
		const background = scene.background;
		const override = scene.overrideMaterial;
		const shadows = renderer.shadowMap.needsUpdate;
		const autoClear = renderer.autoClear;
		for (const o of hidden) o.visible = false;
		scene.background = null;
		scene.overrideMaterial = this.material;
		renderer.shadowMap.needsUpdate = false; // the main pass draws the shadow maps, once
		try {
			renderer.clear();
			renderer.autoClear = false;
			renderer.render(scene, camera);
		} finally {
			for (const o of hidden) o.visible = true;
			scene.background = background;
			scene.overrideMaterial = override;
			renderer.shadowMap.needsUpdate = shadows;
			renderer.autoClear = autoClear;
		}
	}

	/** The pre-pass, then the scene over it: what `renderer.render(scene, camera)` draws, shaded once a pixel. */
	renderScene(renderer, scene, camera) {
		this.render(renderer, scene, camera);
		const autoClear = renderer.autoClear;
		renderer.autoClear = false;
		try {
			renderer.render(scene, camera);
		} finally {
			renderer.autoClear = autoClear;
		}
	}

	dispose() {
		this.material.dispose();
	}
}

const isSPMM = (material) =>
	Array.isArray(material) ? material.some((m) => m?.isSPMMMaterial) : Boolean(material?.isSPMMMaterial);

const FRAGMENT = `layout(location = 0) out highp vec4 pc_fragColor;
void main() {
	pc_fragColor = vec4(0.0);
}
`;
