import {
	Box3,
	Color,
	DirectionalLight,
	Group,
	MathUtils,
	MeshStandardMaterial,
	PCFShadowMap,
	PerspectiveCamera,
	Scene,
	Sphere,
	SRGBColorSpace,
	Vector2,
	Vector3,
	WebGLRenderer,
} from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import constants from "../../schemas/constants.json" with { type: "json" };
import { parseEnvironment, prepareEnvironment } from "../environment/parseEnvironment.js";
import { DEFAULT_ENVIRONMENT_LIGHTS, MAX_LIGHTS } from "../material/constants.js";
import { fetchBytes, urlName } from "../material/fetchFile.js";
import { EDIT_NAMES, effectiveKnobs, KNOB_NAMES, PRESET_NAMES, pickEdits } from "../material/knobs.js";
import { SPMMLoader } from "../material/SPMMLoader.js";
import { SPMMMaterial } from "../material/SPMMMaterial.js";
import { Accumulator } from "./Accumulator.js";
import { CameraRig } from "./CameraRig.js";
import { ContactShadow } from "./ContactShadow.js";
import {
	checkLimits,
	clampOrbit,
	LIMIT_NAMES,
	limitsFromBox,
	orbitOf,
	resolveLimits,
	UNLIMITED,
} from "./cameraMath.js";
import { createGltfLoader } from "./createGltfLoader.js";
import { displayPixels } from "./displayPixels.js";
import { EnvironmentLighting } from "./EnvironmentLighting.js";
import { checkScreenshotOptions, dataUrlBytes, encodePng16, toRgba16 } from "./encodeImage.js";
import { DEFAULT_FRAME_BUDGET_MS, governFrame, initialGovernor, MAX_RENDER_SCALE } from "./frameGovernor.js";
import { jitter } from "./jitter.js";
import { loadEnvironment, STUDIO_ENVIRONMENT_URL } from "./loadEnvironment.js";
import { ProgressTracker } from "./ProgressTracker.js";
import { pickModel } from "./pickModel.js";
import { TONE_MAPPINGS } from "./toneMappings.js";
import { upgradeMaterial, upgradeScene } from "./upgradeScene.js";
import { validateLighting } from "./validateLighting.js";
import { SCENE_VERSION, validateKnobs, validateScene } from "./validateScene.js";
import { MAX_SCALE, validateCamera, validateLight } from "./validateSceneValues.js";

const MM_PER_UV = 10; // the demo models' convention: 1 uv unit = 10 mm of surface (public/models)
const DEFAULT_LIGHTS = [{ direction: [0.6, 0.9, 0.8], color: [1, 1, 1], intensity: Math.PI }];
/**
 * What a slot shows while its SPMM loads (issue 16): a neutral mid grey, rough, lit by the same
 * environment and lights; never disposed (shared by every model).
 */
const NEUTRAL_MATERIAL = new MeshStandardMaterial({ name: "loading", color: 0x8c8c8c, roughness: 0.85 });
/** The direction from the target the camera frames a product from: three-quarter, from above. */
const FRAMING_DIRECTION = new Vector3(0.55, 0.35, 0.76).normalize();
/** The background colour without a scene (the app's dark grey). */
const DEFAULT_BACKGROUND = "#20242a";
/** Shadow maps of the directional lights that cast shadows (issue 15): texels a side, PCF radius. */
const SHADOW_MAP_SIZE = 2048;
const SHADOW_RADIUS = 3; // texels of three's PCF disk: filtered edges
const ENVIRONMENT_SHADOW_MAP_SIZE = 1024; // the environment's shadow maps: softer light, fewer texels
/**
 * The lighting of a scene without these fields (docs/scene.md, version 2; version 1 scenes had
 * none of it): no environment, a colour background, no contact shadow, neutral tone mapping at
 * exposure 1.
 */
export const DEFAULT_LIGHTING = Object.freeze({
	environment: null,
	background: DEFAULT_BACKGROUND,
	exposure: 1,
	toneMapping: "neutral",
	shadow: Object.freeze({ intensity: 0, softness: 1 }),
});
/** Samples per pixel an accumulation gathers when the scene gives none, and the most it may ask for. */
export const DEFAULT_SAMPLES = constants.sampling.defaultSamples;
export const MAX_SAMPLES = constants.sampling.maxSamples;
/** The frame budget's bounds in milliseconds (the scene schema's frameBudgetMs). */
export const MIN_FRAME_BUDGET_MS = 1;
export const MAX_FRAME_BUDGET_MS = 1000;
/** The largest device pixel ratio the viewer takes (a drawing buffer of 8 × 8 pixels a CSS pixel). */
export const MAX_PIXEL_RATIO = 8;
/**
 * The near plane's bounds in metres: a hundredth of the distance to the orbit target within them,
 * so that a close-up of a few texels (millimetres away) is not clipped and depth precision follows
 * the zoom (issue 13's close-up view).
 */
const NEAR_PLANE_M = Object.freeze({ min: 1e-5, max: 0.01 });
/** How long after the controls' last "end" the interaction counts as over (a wheel zoom's ticks), in ms. */
const INTERACTION_TAIL_MS = 150;
/** A vector as a scene file holds it: [x, y, z], rounded to 1e-6 (µm for positions). */
const rounded = (v) => v.toArray().map((x) => Number(x.toFixed(6)));
/**
 * The knobs a material keeps under the governor's cheaper preset: how it filters, not what it
 * costs, and its relief (issue 14: the surface would jump while dragging without it).
 */
const FILTER_KNOBS = ["filter", "pyramid", "parallaxSteps", "shadowing"];
/** The uniforms of an SPMMMaterial that its fast twin shares (edits, tiling, sample, LOD bias). */
const SHARED_UNIFORMS = [
	"spmmTint",
	"spmmRoughnessScale",
	"spmmResidualStrength",
	"spmmUvScale",
	"spmmSample",
	"spmmLodBias",
];

/**
 * The viewer: glTF models whose material slots carry SPMM materials, directional lights, a
 * camera with orbit controls, quality knobs and live edits, rendered on demand. Everything a
 * scene description holds (schemas/scene.schema.json) can be set one piece at a time;
 * `getScene()` returns the current state as one.
 *
 * Knobs and edits (src/material/knobs.js) have their own setters. The knobs a material compiles
 * with are, later ones winning: the preset's (`setQuality`), the viewer's (`setKnobs`, for every
 * material) and the material's own (`setMaterialKnobs`), clamped to what it packs
 * (`effectiveKnobs`). Edits are the material's alone (`editMaterial`).
 *
 * Rendering (docs/rendering.md, issue 13): every change restarts an accumulation of jittered
 * samples (src/viewer/jitter.js) into a float mean (src/viewer/Accumulator.js), one sample an
 * animation frame, until `samples` (setSamples, the scene's `samples`, default 64); then nothing
 * renders until the next change. While the user drags or zooms (or `setInteracting(true)`),
 * frames are one sample at the render scale the frame governor picks (src/viewer/frameGovernor.js)
 * to meet `frameBudgetMs`, and with the preset "fast" when even the smallest scale is over it.
 * `renderSamples(n)` accumulates n samples at once; `screenshot()` shows the converged mean.
 *
 * Events: "progress" ({loaded, total} bytes of one file, totalProgress 0 … 1 of the whole load,
 * never going down), "loaded", "error" ({message}), "render"
 * ({frameMs, samples, mode}, after every frame), "contextlost", "contextrestored". A failed or superseded `loadScene` cancels its
 * downloads still in flight, and no progress event follows its error.
 *
 * GPU resources follow what is shown: a material instance that no slot uses is disposed (or
 * retargeted to the next tiling scale asked for), a loaded material that no slot uses gives its
 * textures back to the GPU (three re-uploads them from the data it keeps when the material is
 * assigned again), and a material no longer loaded under any id leaves the loader cache.
 */
export class Viewer extends EventTarget {
	constructor(canvas, { width = 800, height = 600, pixelRatio = 1 } = {}) {
		super();
		this.canvas = canvas;
		// alpha: the background may be transparent (the display writes alpha 1 otherwise).
		this.renderer = createRenderer(canvas);
		this.renderer.setPixelRatio(checkPixelRatio(pixelRatio, "Viewer"));
		this.renderer.setSize(width, height, false);
		this.renderer.outputColorSpace = SRGBColorSpace;
		// Shadow maps render when a light or a model changes, not on every sample (#addSample).
		this.renderer.shadowMap.enabled = true;
		this.renderer.shadowMap.type = PCFShadowMap;
		this.renderer.shadowMap.autoUpdate = false;
		this.shadowsDirty = true;
		this.scene = new Scene();
		this.environment = new EnvironmentLighting(this.renderer);
		this.environmentSettings = null; // what setEnvironment was given, or null: none
		this.environmentLoad = null; // the AbortController of the environment load in progress
		this.contactShadow = new ContactShadow();
		this.scene.add(this.contactShadow.object);
		this.contactShadowDirty = true;
		this.camera = new PerspectiveCamera(30, width / height, 0.01, 100);
		this.lightGroup = new Group();
		this.environmentShadowGroup = new Group(); // after the key lights: three keeps their order
		this.scene.add(this.lightGroup, this.environmentShadowGroup);
		this.controls = new OrbitControls(this.camera, canvas);
		canvas.tabIndex = 0; // focusable, so that the keyboard reaches the controls
		this.controls.listenToKeyEvents(canvas); // arrow keys pan when the canvas has focus
		canvas.addEventListener("keydown", (event) => this.#keyZoom(event)); // + and − zoom (issue 16)
		this.controls.addEventListener("change", () => {
			this.requestRender();
			this.#cameraEvent("camerachange");
		});
		// Damping, animated moves and auto-rotation (issue 16; src/viewer/CameraRig.js). Orbit, pan,
		// wheel zoom, their damped glide, moves and auto-rotation are interactions; a wheel zoom's
		// ticks each start and end at once, so the end counts after a short tail.
		//
		// The camera's events (issue 17: a CAD host follows the view): "camerastart" and "camerastop"
		// bracket a motion (a drag and its glide, a move, auto-rotation), "camerachange" comes with
		// every change of the camera (each frame of a motion; once for a move at once), each with
		// {position, target, fovDeg, source}. embed.html throttles camerachange for its parent.
		this.cameraRig = new CameraRig(this.controls, {
			requestRender: () => {
				this.requestRender();
				this.#cameraEvent("camerachange");
			},
			onMotion: (moving) => {
				clearTimeout(this.interactionTimer);
				this.#cameraEvent(moving ? "camerastart" : "camerastop");
				if (moving) this.setInteracting(true);
				else this.interactionTimer = setTimeout(() => this.setInteracting(false), INTERACTION_TAIL_MS);
			},
		});
		this.lastCameraChange = null; // the camera of the last camerachange event, as JSON
		this.cameraLimits = {}; // setCameraLimits's own limits, over those from the models' box
		this.models = new Map(); // id → {url, root, slots: Map(slot → meshes)}
		this.materials = new Map(); // id → {url, asset, knobs, edits, instances: Map(scale → SPMMMaterial)}
		this.assignments = new Map(); // `${model}/${slot}` → {model, slot, material, scale}
		this.quality = "full"; // a preset of QUALITY_PRESETS
		this.knobs = {}; // on top of the preset, for every material
		this.bytesLoaded = 0;
		this.lastFrameMs = 0;
		this.pending = false; // an animation frame is requested
		this.mode = "refining"; // of the last frame: "interactive" | "refining" | "converged"
		this.renderScale = MAX_RENDER_SCALE; // of the last frame
		this.restart = true; // the next frame starts the accumulation again
		this.accumulator = new Accumulator(this.renderer);
		this.sampleUniform = { value: 0 }; // spmmSample of every SPMMMaterial: the sample index
		this.samples = DEFAULT_SAMPLES;
		/**
		 * Whether samples after the first are jittered within the pixel (antialiasing). Off only
		 * for benchmarks that isolate another sampling (bench/environment: the environment's).
		 */
		this.jitter = true;
		/**
		 * Whether loadScene streams the materials in two tiers (issue 16): the first frame shows every
		 * lobe at once, the residuals follow. Off for pages that want only the finished picture (the
		 * screenshot page), which then compile one shader per material, not two.
		 */
		this.streaming = true;
		this.frameBudgetMs = DEFAULT_FRAME_BUDGET_MS;
		this.interacting = false;
		this.governor = initialGovernor(); // its scale and preset while interacting
		this.fastTwins = new Map(); // SPMMMaterial → its twin with the preset fast (the governor's)
		this.fastShown = false; // the twins are on the meshes
		this.contextLost = false;
		this.loads = new Map(); // url → {first, full} Promises (SPMMLoader.stream): a material used twice is fetched once
		this.sceneLoad = null; // the AbortController of the loadScene in progress
		this.loadTracker = null; // its ProgressTracker (one monotonic figure for the whole load)
		canvas.addEventListener("webglcontextlost", (event) => {
			event.preventDefault(); // lets the browser restore it
			this.contextLost = true;
			this.dispatchEvent(new Event("contextlost"));
		});
		canvas.addEventListener("webglcontextrestored", () => {
			// three re-creates its GL state; textures and programs upload again from the data they
			// keep (DataTexture arrays, geometry buffers) on the next render.
			this.contextLost = false;
			this.restart = true;
			// The shadow maps', the contact shadow's and the PMREM's contents went with the context.
			this.shadowsDirty = true;
			this.contactShadowDirty = true;
			this.environment.restorePmrem();
			this.#environmentChanged();
			this.render();
			this.dispatchEvent(new Event("contextrestored"));
		});
		this.#applyLighting(DEFAULT_LIGHTING);
		this.setLights(DEFAULT_LIGHTS);
		this.setCamera({ position: [0.25, 0.18, 0.32], target: [0, 0.04, 0], fovDeg: 30 });
	}

	// --- scene ----------------------------------------------------------------------------------

	/**
	 * Replaces what is shown by a scene description (older forms of the knobs too,
	 * src/viewer/upgradeScene.js); URLs resolve against `baseUrl`. Only the materials that some
	 * assignment uses are fetched. A scene without quality or knobs shows the preset full.
	 *
	 * With `streaming` (the default, `viewer.streaming`; issue 16) the materials come in two tiers
	 * (src/material/firstTier.js): a "preview" event once every slot shows its material's first
	 * tier (every lobe, no residual), "upgrade" as each material gets its residual, and "loaded"
	 * (and the Promise) when all have; progress is one figure over the bytes of both tiers.
	 */
	async loadScene(
		document,
		{ baseUrl = globalThis.location?.href, where = "scene", streaming = this.streaming } = {},
	) {
		this.sceneLoad?.abort(new Error("another scene is loading"));
		const controller = new AbortController();
		this.sceneLoad = controller;
		const { signal } = controller;
		// Streaming: the residuals are requested only once every model, the environment and every
		// material's first tier are in (they would share the bandwidth with the first frame's bytes).
		let openGate;
		const gate = new Promise((resolve) => {
			openGate = resolve;
		});
		try {
			const scene = upgradeScene(validateScene(document, where));
			this.#clear(); // the loader cache stays until the new scene is in: it may reuse materials
			this.name = scene.name;
			this.quality = scene.quality;
			this.knobs = { ...scene.knobs };
			this.samples = scene.samples ?? DEFAULT_SAMPLES;
			this.frameBudgetMs = scene.frameBudgetMs ?? DEFAULT_FRAME_BUDGET_MS;
			this.#applyLighting(scene);
			if (scene.canvas) this.setSize(scene.canvas.width ?? this.width, scene.canvas.height ?? this.height);
			const used = new Set(scene.assignments.map((a) => a.material));
			// A shopper's choices per slot (issue 16; the app's swatches), and the scene's entries of
			// their materials, which load only when chosen; getScene writes both back.
			this.alternatives = new Map(
				scene.assignments
					.filter((a) => a.alternatives)
					.map((a) => [`${a.model}/${a.slot}`, [...a.alternatives]]),
			);
			this.sceneMaterials = new Map(
				scene.materials.map((m) => [m.id, { ...m, url: new URL(m.url, baseUrl).href }]),
			);
			const environment = scene.environment
				? {
						...scene.environment,
						...(scene.environment.url ? { url: new URL(scene.environment.url, baseUrl).href } : {}),
					}
				: null;
			// An environment that fails is reported (the "error" event, environmentError) and the
			// studio environment stands in: the scene still shows, lit (issue 15).
			this.environmentError = null;
			const materials = scene.materials.filter((m) => used.has(m.id));
			const tracker = new ProgressTracker([
				"environment",
				...scene.models.map((m) => `model:${m.id}`),
				...materials.map((m) => `material:${m.id}`),
			]);
			this.loadTracker = tracker;
			const done = (key) => (result) => {
				if (this.loadTracker === tracker) this.#taskDone(key);
				return result;
			};
			await Promise.all([
				this.setEnvironment(environment, { signal, where: `${where}: field environment` })
					.catch((error) => {
						if (!signal.aborted) this.environmentError = error;
					})
					.then(done("environment")),
				...scene.models.map((m) => {
					const neutralSlots = new Set(scene.assignments.filter((a) => a.model === m.id).map((a) => a.slot));
					return this.loadModel({ ...m, url: new URL(m.url, baseUrl).href }, { signal, neutralSlots }).then(
						done(`model:${m.id}`),
					);
				}),
				...materials.map((m) =>
					this.loadMaterial(m.id, new URL(m.url, baseUrl).href, m, { signal, streaming, gate }),
				),
			]).finally(openGate);
			if (signal.aborted) throw signal.reason;
			for (const a of scene.assignments) this.assignMaterial(a.model, a.slot, a.material, { scale: a.scale });
			if (scene.lights) this.setLights(scene.lights);
			if (scene.camera) this.setCamera(scene.camera);
			else this.frameModels(); // a scene without a camera shows its product whole (issue 16)
			// Every slot has its material (the first tier, when streaming): the next frame is the
			// first with the real materials. Then the residuals come and each material upgrades.
			this.dispatchEvent(new Event("preview"));
			this.requestRender();
			await Promise.all(materials.map((m) => this.upgraded(m.id).then(done(`material:${m.id}`))));
			if (signal.aborted) throw signal.reason;
			this.dispatchEvent(new Event("loaded"));
			this.requestRender();
		} catch (error) {
			const superseded = signal.aborted && this.sceneLoad !== controller;
			controller.abort(error); // the downloads still in flight stop, and report no progress
			if (!superseded) this.reportError(error);
			throw error;
		} finally {
			if (this.sceneLoad === controller) {
				this.sceneLoad = null;
				this.loadTracker = null;
			}
			if (!this.sceneLoad) this.#releaseUnused(); // else the next scene's loads are in the cache
		}
	}

	/**
	 * A camera event (see the constructor) with the camera now and what moves it. A change that
	 * moved nothing is not one: during a drag both the controls' "change" and the rig's step report
	 * the same frame's camera.
	 */
	#cameraEvent(type) {
		const camera = this.getCamera();
		if (type === "camerachange") {
			const key = JSON.stringify(camera);
			if (key === this.lastCameraChange) return;
			this.lastCameraChange = key;
		}
		const source = this.cameraRig?.source ?? "none";
		this.dispatchEvent(new CustomEvent(type, { detail: { ...camera, source } }));
	}

	/** The camera as a scene holds it: {position, target, fovDeg} (metres, rounded to µm; degrees). */
	getCamera() {
		return {
			position: rounded(this.camera.position),
			target: rounded(this.controls.target),
			fovDeg: this.camera.fov,
		};
	}

	/** The current state as a scene description (what loadScene reads). */
	getScene() {
		const choices = (a) => this.alternatives?.get(`${a.model}/${a.slot}`);
		return {
			format: "spmm-scene",
			version: SCENE_VERSION,
			...(this.name ? { name: this.name } : {}),
			canvas: { width: this.width, height: this.height },
			background: this.background,
			environment: this.environmentSettings ? { ...this.environmentSettings } : null,
			exposure: this.exposure,
			toneMapping: this.toneMapping,
			shadow: { intensity: this.contactShadow.intensity, softness: this.contactShadow.softness },
			models: [...this.models].map(([id, m]) => ({
				id,
				url: m.url,
				position: rounded(m.root.position),
				rotationDeg: m.root.rotation
					.toArray()
					.slice(0, 3)
					.map((r) => Number(MathUtils.radToDeg(r).toFixed(6))),
				scale: m.root.scale.x,
			})),
			materials: [
				...[...this.materials].map(([id, m]) => ({
					id,
					url: m.url,
					...m.edits,
					...(Object.keys(m.knobs).length ? { knobs: { ...m.knobs } } : {}),
				})),
				// Alternatives not chosen yet (issue 16): their scene entries, so that the scene loads back.
				...[...new Set([...this.assignments.values()].flatMap((a) => choices(a) ?? []))]
					.filter((id) => !this.materials.has(id) && this.sceneMaterials?.has(id))
					.map((id) => ({ ...this.sceneMaterials.get(id) })),
			],
			assignments: [...this.assignments.values()].map((a) => ({
				...a,
				...(choices(a) ? { alternatives: [...choices(a)] } : {}),
			})),
			lights: this.lights.map((l) => ({
				...l,
				direction: [...l.direction],
				color: [...l.color],
			})),
			camera: this.getCamera(),
			quality: this.quality,
			...(Object.keys(this.knobs).length ? { knobs: { ...this.knobs } } : {}),
			samples: this.samples,
			frameBudgetMs: this.frameBudgetMs,
		};
	}

	/** Removes every model, material and assignment, and frees their GPU resources. */
	clear() {
		this.#clear();
		this.#releaseUnused();
	}

	#clear() {
		for (const model of this.models.values()) this.scene.remove(model.root);
		for (const model of this.models.values()) disposeModel(model);
		for (const material of this.materials.values())
			for (const m of material.instances.values()) this.#disposeInstance(m);
		this.models.clear();
		this.materials.clear();
		this.assignments.clear();
		this.#modelsChanged();
	}

	/**
	 * Disposes the material instances no assignment uses, gives back the GPU textures of the
	 * materials no instance uses, and drops from the loader cache (disposing) the materials no id
	 * holds.
	 */
	#releaseUnused() {
		const used = new Set();
		for (const a of this.assignments.values()) {
			const instance = this.materials.get(a.material)?.instances.get(a.scale ?? 1);
			if (instance) used.add(instance);
		}
		const usedAssets = new Set([...used].map((instance) => instance.asset));
		for (const material of this.materials.values()) {
			for (const [scale, instance] of material.instances) {
				if (used.has(instance)) continue;
				this.#disposeInstance(instance);
				material.instances.delete(scale);
			}
			if (!usedAssets.has(material.asset)) material.asset.dispose();
		}
		const held = new Set([...this.materials.values()].map((m) => m.url));
		for (const [url, load] of this.loads) {
			if (held.has(url)) continue;
			this.loads.delete(url);
			for (const tier of [load.first, load.full])
				tier.then(
					(asset) => asset.dispose(),
					() => {},
				);
		}
	}

	// --- models and materials -------------------------------------------------------------------

	/**
	 * Loads a glTF/GLB model from a URL or from bytes; returns its material slot names (the glTF
	 * material names; unnamed materials become "slot-N").
	 * @param {{id: string, url?: string, bytes?: ArrayBuffer, position?: number[],
	 *   rotationDeg?: number[], scale?: number}} options
	 */
	async loadModel({ id, url, bytes, position, rotationDeg, scale }, { signal, neutralSlots } = {}) {
		const onProgress = (loaded, total) => {
			if (!signal?.aborted) this.progress(loaded, total, `model:${id}`);
		};
		const data = bytes ?? (await fetchBytes(url, { onProgress, signal }));
		const where = url ?? `model ${id}`;
		let gltf;
		try {
			gltf = await createGltfLoader(this.renderer).parseAsync(data, url ? new URL(".", url).href : "");
		} catch (error) {
			throw new Error(`${where}: not a readable glTF/GLB model (${error.message})`, { cause: error });
		}
		this.bytesLoaded += data.byteLength;
		if (signal?.aborted) throw signal.reason;
		if (this.models.has(id)) this.removeModel(id);
		const root = gltf.scene;
		root.name = id;
		if (position) root.position.fromArray(position);
		if (rotationDeg) root.rotation.set(...rotationDeg.map((d) => MathUtils.degToRad(d)));
		if (scale) root.scale.setScalar(scale);
		const slots = new Map();
		const flipped = new Set();
		let unnamed = 0;
		const names = new Map();
		root.traverse((object) => {
			if (!object.isMesh) return;
			const original = object.material;
			if (!names.has(original)) names.set(original, original.name || `slot-${unnamed++}`);
			const slot = names.get(original);
			const geometry = object.geometry;
			const tangent = geometry.attributes.tangent;
			if (tangent && !flipped.has(geometry)) {
				// glTF tangents (MikkTSpace on glTF's v-down uvs) give cross(N, T)·w = −∂P/∂v; the
				// material frame's y axis is +∂P/∂v (texel rows grow with v, as computeTangents'
				// tangents have it), so the handedness is flipped once per geometry.
				for (let i = 0; i < tangent.count; i++) tangent.setW(i, -tangent.getW(i));
				flipped.add(geometry);
			} else if (!tangent && geometry.index && geometry.attributes.uv) {
				geometry.computeTangents();
			}
			object.userData.slot = slot;
			object.userData.original = original;
			// The key lights' shadow maps (issue 15): every part shadows and is shadowed.
			object.castShadow = true;
			object.receiveShadow = true;
			if (!slots.has(slot)) slots.set(slot, []);
			slots.get(slot).push(object);
			// A slot whose SPMM is still on its way shows a neutral grey, not the glTF's placeholder
			// colour (issue 16: a white toe-cap, then a jump to leather).
			if (neutralSlots?.has(slot)) object.material = NEUTRAL_MATERIAL;
		});
		this.models.set(id, { url: url ?? `bytes:${id}`, root, slots });
		this.scene.add(root);
		this.#modelsChanged();
		return [...slots.keys()];
	}

	removeModel(id) {
		const model = this.models.get(id);
		if (!model) return;
		this.scene.remove(model.root);
		disposeModel(model);
		this.models.delete(id);
		for (const key of [...this.assignments.keys()])
			if (key.startsWith(`${id}/`)) this.assignments.delete(key);
		this.#releaseUnused();
		this.#modelsChanged();
	}

	/**
	 * Loads a packed SPMM material under an id (fetched once per URL); returns its manifest.
	 * `settings`: its edits and knobs, as a scene's material entry holds them (id and url ignored).
	 * `signal` cancels its downloads (and those of anyone waiting for the same URL).
	 *
	 * `streaming` (issue 16; src/material/firstTier.js): it resolves as soon as the material's first
	 * tier (every lobe, no residual) is in, and the material then upgrades in place, on every mesh
	 * it is on, when the residual has come; `gate` (a Promise) holds the residual's downloads back
	 * until it settles. The upgrade's Promise is `viewer.upgraded(id)`.
	 */
	async loadMaterial(id, url, settings = {}, { signal, streaming = false, gate } = {}) {
		const { knobs = {}, ...fields } = upgradeMaterial(settings);
		validateKnobs(knobs, `loadMaterial ${id}: knobs`);
		if (!this.loads.has(url)) {
			const onProgress = ({ loaded, total }) => {
				if (!signal?.aborted) this.progress(loaded, total, `material:${id}`);
			};
			const load = new SPMMLoader().stream(url, { onProgress, signal, gate, tiers: streaming });
			let counted = 0; // the bytes of this load in bytesLoaded (not the direction tables it shared)
			const count = (asset) => {
				this.bytesLoaded += asset.fetchedBytes - counted;
				counted = asset.fetchedBytes;
				return asset;
			};
			load.first.then(count, () => {});
			load.full = load.full.then(count);
			load.full.catch(() => {
				if (this.loads.get(url) === load) this.loads.delete(url); // a later try may succeed
			});
			this.loads.set(url, load);
		}
		const load = this.loads.get(url);
		const asset = await (streaming ? load.first : load.full);
		if (signal?.aborted) throw signal.reason;
		const material = {
			url,
			asset,
			knobs: { ...knobs },
			edits: pickEdits(fields),
			instances: new Map(),
		};
		material.upgraded =
			asset.tier === "full"
				? Promise.resolve()
				: load.full.then((full) => {
						if (this.materials.get(id) === material) this.#upgradeMaterial(material, full);
					});
		material.upgraded.catch(() => {}); // loadScene (or the caller of upgraded) reports it
		this.materials.set(id, material);
		return asset.manifest;
	}

	/** Resolves when material `id` has its whole tier (at once for one that did not stream). */
	upgraded(id) {
		const material = this.materials.get(id);
		if (!material) return Promise.reject(new Error(`upgraded: no material ${id}`));
		return material.upgraded;
	}

	/**
	 * The streamed material's whole asset in place of its first tier: every instance is made again
	 * on it (its tiling, edits and knobs; the knobs now reach the residual) and put on the meshes
	 * that showed the old one, or its fast twin; the old instances and the first tier's textures go.
	 */
	#upgradeMaterial(material, asset) {
		const old = material.asset;
		if (old === asset) return;
		material.asset = asset;
		const replaced = new Map(); // old instance → new
		for (const [scale, instance] of material.instances) {
			const next = this.#newInstance(material, instance.uniforms.spmmUvScale.value.clone());
			material.instances.set(scale, next);
			replaced.set(instance, next);
		}
		for (const model of this.models.values())
			for (const meshes of model.slots.values())
				for (const mesh of meshes) {
					const shown = mesh.material.userData?.fullQuality ?? mesh.material;
					const next = replaced.get(shown);
					if (next) mesh.material = this.fastShown ? this.#fastTwin(next) : next;
				}
		for (const instance of replaced.keys()) this.#disposeInstance(instance);
		old.dispose();
		this.dispatchEvent(new CustomEvent("upgrade", { detail: { url: material.url } }));
		this.requestRender();
	}

	/** Puts material `materialId` on every mesh of `slot` in model `modelId`. */
	assignMaterial(modelId, slot, materialId, { scale = 1 } = {}) {
		const model = this.models.get(modelId);
		if (!model) throw new Error(`assignMaterial: no model ${modelId}`);
		const meshes = model.slots.get(slot);
		if (!meshes)
			throw new Error(
				`assignMaterial: model ${modelId} has no slot ${slot}; it has ${[...model.slots.keys()].join(", ")}`,
			);
		const material = this.materials.get(materialId);
		if (!material) throw new Error(`assignMaterial: no material ${materialId}`);
		if (!((scale ?? 1) > 0 && (scale ?? 1) <= MAX_SCALE))
			throw new Error(`assignMaterial: scale ${scale} must be positive and at most ${MAX_SCALE}`);
		this.assignments.set(`${modelId}/${slot}`, {
			model: modelId,
			slot,
			material: materialId,
			...(scale !== 1 ? { scale } : {}),
		});
		const instance = this.#instance(materialId, material, scale ?? 1);
		for (const mesh of meshes) mesh.material = instance;
		this.#releaseUnused();
		this.requestRender();
	}

	/**
	 * One SPMMMaterial per (material, tiling scale) in use: the repeats per uv unit differ. An
	 * instance at a scale no assignment uses any more takes the new scale (a uniform), so a swap
	 * neither compiles nor keeps another.
	 */
	#instance(materialId, material, scale) {
		const size = material.asset.manifest.physicalSize;
		const uvScale = new Vector2((MM_PER_UV / size.widthMm) * scale, (MM_PER_UV / size.heightMm) * scale);
		if (!material.instances.has(scale)) {
			const inUse = (s) =>
				[...this.assignments.values()].some((a) => a.material === materialId && (a.scale ?? 1) === s);
			const idle = [...material.instances.keys()].find((s) => !inUse(s));
			let instance;
			if (idle !== undefined) {
				instance = material.instances.get(idle);
				material.instances.delete(idle);
				instance.uniforms.spmmUvScale.value.copy(uvScale);
			} else {
				instance = this.#newInstance(material, uvScale);
			}
			material.instances.set(scale, instance);
		}
		return material.instances.get(scale);
	}

	/** A new SPMMMaterial of `material` (its asset, knobs and edits) at repeats `uvScale`. */
	#newInstance(material, uvScale) {
		const instance = this.#shareSample(
			new SPMMMaterial(material.asset, {
				uvScale,
				quality: this.quality,
				knobs: { ...this.knobs, ...material.knobs },
				sampleUniform: this.sampleUniform,
				environment: this.#environmentLights(),
			}),
		);
		applyEdits(instance, material.edits);
		return instance;
	}

	/**
	 * The sample index uniform shared by every material (design: SPMMMaterial's option
	 * sampleUniform); set here too, so that a material without the option shares it as well.
	 */
	#shareSample(instance) {
		if (instance.uniforms.spmmSample !== this.sampleUniform)
			instance.uniforms.spmmSample = this.sampleUniform;
		return instance;
	}

	/** Puts the knobs in force on every instance of `material` (and on its fast twin's filter). */
	#applyKnobs(material) {
		const knobs = { ...this.knobs, ...material.knobs };
		for (const instance of material.instances.values()) {
			instance.setQuality(this.quality, knobs);
			this.fastTwins.get(instance)?.setQuality("fast", filterKnobs(knobs));
		}
	}

	/**
	 * The governor's cheaper twin of an instance: the preset fast (with the instance's filter
	 * knobs), sharing its uniform objects of edits, tiling and the sample index, so a change
	 * reaches both. A twin of its own keeps both programs compiled: switching a material's preset
	 * back and forth would recompile (three releases a program no material uses).
	 */
	#fastTwin(instance) {
		if (!this.fastTwins.has(instance)) {
			const entry = [...this.materials.values()].find((m) => [...m.instances.values()].includes(instance));
			const knobs = entry ? { ...this.knobs, ...entry.knobs } : {};
			const twin = new SPMMMaterial(instance.asset, {
				quality: "fast",
				knobs: filterKnobs(knobs),
				sampleUniform: this.sampleUniform,
				environment: this.#environmentLights(),
			});
			for (const name of SHARED_UNIFORMS) {
				if (instance.uniforms[name]) twin.uniforms[name] = instance.uniforms[name];
			}
			twin.userData.fullQuality = instance;
			this.fastTwins.set(instance, twin);
		}
		return this.fastTwins.get(instance);
	}

	#disposeInstance(instance) {
		instance.dispose();
		this.fastTwins.get(instance)?.dispose();
		this.fastTwins.delete(instance);
	}

	/** Puts the fast twins on every mesh (`fast`), or the instances back. */
	#showFast(fast) {
		this.fastShown = fast;
		for (const model of this.models.values()) {
			for (const meshes of model.slots.values()) {
				for (const mesh of meshes) {
					const full = mesh.material.userData?.fullQuality ?? mesh.material;
					if (!full.isSPMMMaterial) continue;
					mesh.material = fast ? this.#fastTwin(full) : full;
				}
			}
		}
	}

	/** Live edits of a material: tint [r, g, b], roughnessScale, residualStrength. */
	editMaterial(id, edits) {
		const material = this.materials.get(id);
		if (!material) throw new Error(`editMaterial: no material ${id}`);
		const other = Object.keys(edits).find((name) => !EDIT_NAMES.includes(name));
		if (other !== undefined) {
			const hint = KNOB_NAMES.includes(other) ? `; it is a knob (setMaterialKnobs)` : "";
			throw new Error(`editMaterial: ${other} is not an edit (${EDIT_NAMES.join(", ")})${hint}`);
		}
		Object.assign(material.edits, edits);
		for (const instance of material.instances.values()) applyEdits(instance, material.edits);
		this.requestRender();
	}

	/** The knobs material `id` compiles with, clamped to what it packs. */
	effectiveKnobs(id) {
		const material = this.materials.get(id);
		if (!material) throw new Error(`effectiveKnobs: no material ${id}`);
		return effectiveKnobs(material.asset.manifest, this.quality, this.knobs, material.knobs);
	}

	// --- lights, camera, quality ----------------------------------------------------------------

	/**
	 * Directional lights: [{direction (towards the light), color [r, g, b], intensity,
	 * castShadow}]; a light that casts shadows has a shadow map with filtered (PCF) edges, on SPMM
	 * and standard materials alike (issue 15).
	 */
	setLights(lights) {
		if (lights.length > MAX_LIGHTS)
			throw new Error(`setLights: at most ${MAX_LIGHTS} lights, got ${lights.length}`);
		lights.forEach((l, i) => {
			try {
				validateLight(l, `lights/${i}`);
			} catch (error) {
				throw new Error(`setLights: ${error.message}`);
			}
		});
		for (const light of this.lightGroup.children) light.shadow?.dispose();
		this.lightGroup.clear();
		this.lights = lights.map((l) => ({
			direction: [...l.direction],
			color: [...(l.color ?? [1, 1, 1])],
			intensity: l.intensity ?? Math.PI,
			...(l.castShadow ? { castShadow: true } : {}),
		}));
		for (const l of this.lights) {
			const light = new DirectionalLight(new Color(...l.color), l.intensity);
			light.position.copy(new Vector3(...l.direction).normalize());
			light.userData.direction = light.position.clone();
			if (l.castShadow) {
				light.castShadow = true;
				light.shadow.mapSize.set(SHADOW_MAP_SIZE, SHADOW_MAP_SIZE);
				light.shadow.radius = SHADOW_RADIUS;
			}
			this.lightGroup.add(light, light.target);
		}
		// three puts the lights that cast shadows first, the key lights' before the environment's.
		this.environment.uniforms.spmmEnvShadowOffset.value = this.lights.filter((l) => l.castShadow).length;
		this.#fitShadowCameras();
		this.requestRender();
	}

	/**
	 * The environment's shadows (issue 15; docs/shadows.md): one shadow-only light (intensity 0,
	 * a shadow map) in the direction of each of the `shadows` strongest median-cut lights, whose
	 * visibility the SPMMs' environment loop multiplies that light (and the importance-sampled
	 * lights of its region) by.
	 */
	#environmentShadowLights() {
		for (const light of this.environmentShadowGroup.children) light.shadow?.dispose();
		this.environmentShadowGroup.clear();
		const { shadows } = this.#environmentLights();
		const lights = shadows ? this.environment.lightsFor(0).slice(0, shadows) : [];
		for (const l of lights) {
			const light = new DirectionalLight(0x000000, 0);
			light.userData.direction = l.direction.clone();
			light.position.copy(l.direction);
			light.castShadow = true;
			light.shadow.mapSize.set(ENVIRONMENT_SHADOW_MAP_SIZE, ENVIRONMENT_SHADOW_MAP_SIZE);
			light.shadow.radius = SHADOW_RADIUS;
			this.environmentShadowGroup.add(light, light.target);
		}
		this.#fitShadowCameras();
	}

	/**
	 * The shadow cameras of the lights that cast shadows, fitted around the models' bounding
	 * sphere (so the whole product shadows at the map's full resolution), and a new shadow map.
	 */
	#fitShadowCameras() {
		const box = this.#modelsBox();
		const sphere = box.isEmpty() ? new Sphere(new Vector3(), 1) : box.getBoundingSphere(new Sphere());
		const r = Math.max(sphere.radius, 1e-3);
		for (const light of [...this.lightGroup.children, ...this.environmentShadowGroup.children]) {
			if (!light.isDirectionalLight || !light.castShadow) continue;
			const direction = light.userData.direction.clone().normalize();
			light.target.position.copy(sphere.center);
			light.position.copy(sphere.center).addScaledVector(direction, 2 * r);
			const camera = light.shadow.camera;
			Object.assign(camera, { left: -r, right: r, top: r, bottom: -r, near: r / 100, far: 4 * r });
			camera.updateProjectionMatrix();
			// Biases in the map's depth range and in world units along the normal: a 300 mm shoe
			// needs about 1 mm of normal offset against acne at 2048 texels.
			light.shadow.bias = -0.0005;
			light.shadow.normalBias = r / 200;
			light.updateMatrixWorld();
			light.target.updateMatrixWorld();
		}
		this.shadowsDirty = true;
	}

	/** The world bounding box of every model (empty without one). */
	#modelsBox() {
		const box = new Box3();
		for (const model of this.models.values()) box.expandByObject(model.root);
		return box;
	}

	/** After models come, go or move: the shadow cameras, the contact shadow, the camera's limits and a new frame. */
	#modelsChanged() {
		this.#fitShadowCameras();
		this.contactShadowDirty = true;
		this.#applyCameraLimits();
		this.requestRender();
	}

	// --- under real light (issue 15; docs/environment.md) ---------------------------------------

	/**
	 * The environment: null for none, or {url?, intensity?, rotationDeg?, lights?, sampling?}
	 * (url: an equirectangular .hdr or .exr; without one the studio environment the viewer ships).
	 * Standard materials get its PMREM, SPMMs `lights` directional lights (median cut; with
	 * sampling "accumulate" importance-sampled ones on every later sample of the accumulation).
	 * A file that fails to load or parse reports the error (and throws it) and leaves the
	 * studio environment in its place, so the product never goes dark. `bytes` (with `name`, for
	 * messages): the file's contents, read instead of fetching a URL (the app's file picker).
	 */
	async setEnvironment(
		settings,
		{ signal, where = "setEnvironment", bytes, name = "environment file" } = {},
	) {
		const valid = validateLighting(
			{ environment: settings },
			where.replace(/: field environment$/, ""),
		).environment;
		this.environmentLoad?.abort(new Error("another environment is loading"));
		if (!valid) {
			this.environmentSettings = null;
			this.#environmentChanged();
			return;
		}
		const controller = new AbortController();
		this.environmentLoad = controller;
		const abort = () => controller.abort(signal.reason);
		signal?.addEventListener("abort", abort);
		const environment = this.environment;
		const url = bytes ? `bytes:${name}` : (valid.url ?? STUDIO_ENVIRONMENT_URL);
		try {
			if (environment.url !== url || bytes) {
				if (bytes) await prepareEnvironment(bytes); // the EXR decoder, for an .exr
				const map = bytes
					? parseEnvironment(bytes, name)
					: await loadEnvironment(url, {
							signal: controller.signal,
							where: valid.url ? urlName(url) : "the studio environment",
							onProgress: (loaded, total) => this.progress(loaded, total, "environment"),
						});
				if (controller.signal.aborted) throw controller.signal.reason;
				environment.setMap(map);
				environment.url = url;
			}
			environment.setCount(valid.lights ?? DEFAULT_ENVIRONMENT_LIGHTS);
			environment.setSampling(valid.sampling ?? "accumulate");
			environment.setIntensity(valid.intensity ?? 1);
			environment.setRotation(valid.rotationDeg ?? 0);
			this.environmentSettings = { ...valid, ...(bytes ? { url: url } : {}) };
		} catch (error) {
			if (controller.signal.aborted && this.environmentLoad !== controller) throw error; // superseded
			// The viewer keeps running, lit: the studio environment stands in (issue 15).
			if (url !== STUDIO_ENVIRONMENT_URL) {
				const { url: _failed, ...studio } = valid;
				await this.setEnvironment(studio).catch(() => {}); // the studio file is the viewer's own
			}
			if (!signal?.aborted) this.reportError(error);
			throw error;
		} finally {
			signal?.removeEventListener("abort", abort);
			if (this.environmentLoad === controller) this.environmentLoad = null;
		}
		this.#environmentChanged();
	}

	/**
	 * {count, shadows, uniforms} of the environment's lights every SPMMMaterial loops over (0:
	 * none) and of those of them with a shadow map.
	 */
	#environmentLights() {
		const on = Boolean(this.environmentSettings && this.environment.map);
		const count = on ? this.environment.count : 0;
		const shadows = Math.min(count, on ? (this.environmentSettings.shadows ?? 0) : 0);
		return { count, shadows, uniforms: this.environment.uniforms };
	}

	/** After the environment changes: the scene's PMREM and background, and every SPMM's lights. */
	#environmentChanged() {
		const on = Boolean(this.environmentSettings && this.environment.map);
		const environment = this.environment;
		this.scene.environment = on ? environment.pmrem.texture : null;
		this.scene.environmentIntensity = environment.intensity;
		this.scene.environmentRotation.copy(environment.euler);
		this.scene.backgroundRotation.copy(environment.euler);
		this.scene.backgroundIntensity = environment.intensity;
		const lights = this.#environmentLights();
		for (const material of this.materials.values()) {
			for (const instance of material.instances.values()) {
				for (const m of [instance, this.fastTwins.get(instance)]) {
					if (m) m.setEnvironmentLights(lights.count, lights.uniforms, { shadows: lights.shadows });
				}
			}
		}
		this.#environmentShadowLights();
		this.#applyBackground();
		this.requestRender();
	}

	/** The background: a colour "#rrggbb", "transparent" or "environment". */
	setBackground(background) {
		const { background: valid } = validateLighting({ background }, "setBackground");
		this.background = valid;
		this.#applyBackground();
		this.requestRender();
	}

	/** scene.background of the background setting; the colour while the environment is missing. */
	#applyBackground() {
		const background = this.background ?? DEFAULT_BACKGROUND;
		if (background === "environment" && this.environmentSettings && this.environment.texture) {
			this.scene.background = this.environment.texture;
		} else if (background === "transparent") {
			this.scene.background = null;
		} else {
			this.scene.background = new Color(background.startsWith("#") ? background : DEFAULT_BACKGROUND);
		}
	}

	/** Exposure: a multiplier of the radiance before tone mapping (1 leaves it). */
	setExposure(exposure) {
		this.renderer.toneMappingExposure = validateLighting({ exposure }, "setExposure").exposure;
		this.requestRender();
	}

	get exposure() {
		return this.renderer.toneMappingExposure;
	}

	/** The tone mapping: "neutral" (Khronos PBR Neutral), "aces" (ACES filmic) or "agx". */
	setToneMapping(name) {
		validateLighting({ toneMapping: name }, "setToneMapping");
		this.toneMapping = name;
		this.renderer.toneMapping = TONE_MAPPINGS[name];
		this.requestRender();
	}

	/** The contact shadow under the models: {intensity 0…1 (0: none), softness 0…1}. */
	setShadow(shadow) {
		const { shadow: valid } = validateLighting({ shadow }, "setShadow");
		if (valid.intensity !== undefined) this.contactShadow.intensity = valid.intensity;
		if (valid.softness !== undefined && valid.softness !== this.contactShadow.softness) {
			this.contactShadow.softness = valid.softness;
			this.contactShadowDirty = true;
		}
		this.requestRender();
	}

	/** The lighting fields of a (validated, upgraded) scene, the defaults for those it lacks. */
	#applyLighting(scene) {
		this.background = scene.background ?? DEFAULT_LIGHTING.background;
		this.setExposure(scene.exposure ?? DEFAULT_LIGHTING.exposure);
		this.setToneMapping(scene.toneMapping ?? DEFAULT_LIGHTING.toneMapping);
		this.setShadow({ ...DEFAULT_LIGHTING.shadow, ...scene.shadow });
		this.#applyBackground();
	}

	/**
	 * Points the camera at the centre of the models' bounding box from a three-quarter view, at
	 * the nearest distance where every corner of the box is in view with a 10 % margin (issue 16:
	 * a product framed on load).
	 */
	frameModels() {
		const box = this.#modelsBox();
		if (box.isEmpty()) return;
		const center = box.getCenter(new Vector3());
		const distance = this.#fitDistance(box, center, FRAMING_DIRECTION);
		const position = center.clone().addScaledVector(FRAMING_DIRECTION, distance);
		this.setCamera({ position: position.toArray(), target: center.toArray() });
	}

	/**
	 * Moves the camera back along its own line of sight until every corner of the models' box is
	 * in view with a 10 % margin, never nearer and never turning (issue 16: on a 390 × 844 phone
	 * the demo's camera, set for a landscape view, cut the shoe off at both sides). The app calls it
	 * when its view fills a window of any shape. Returns whether the camera moved.
	 */
	fitModelsInView() {
		const box = this.#modelsBox();
		if (box.isEmpty()) return false;
		const target = this.controls.target.clone();
		const offset = this.camera.position.clone().sub(target);
		const current = offset.length();
		if (!(current > 0)) return false;
		const back = offset.divideScalar(current);
		const needed = this.#fitDistance(box, target, back);
		if (needed <= current * (1 + 1e-9)) return false;
		this.setCamera({ position: target.addScaledVector(back, needed).toArray() });
		return true;
	}

	/**
	 * The least distance from `target` along `back` (a unit vector from the target to the camera)
	 * at which every corner of `box` is in the camera's view with a 10 % margin.
	 */
	#fitDistance(box, target, back) {
		const worldUp = Math.abs(back.y) > 0.999 ? new Vector3(0, 0, -1) : new Vector3(0, 1, 0);
		const right = worldUp.cross(back).normalize();
		const up = back.clone().cross(right);
		const tanV = Math.tan(MathUtils.degToRad(this.camera.fov) / 2);
		const tanH = tanV * this.camera.aspect;
		const margin = 1.1;
		let distance = 0;
		for (const x of [box.min.x, box.max.x])
			for (const y of [box.min.y, box.max.y])
				for (const z of [box.min.z, box.max.z]) {
					const c = new Vector3(x, y, z).sub(target);
					const need = Math.max(
						(margin * Math.abs(c.dot(right))) / tanH,
						(margin * Math.abs(c.dot(up))) / tanV,
					);
					distance = Math.max(distance, c.dot(back) + need);
				}
		return distance;
	}

	/** Keyboard zoom on the focused canvas: + (or =) nearer, − farther, as the wheel, when zoom is on. */
	#keyZoom(event) {
		const { enabled, enableZoom } = this.controls;
		if (!enabled || !enableZoom || event.ctrlKey || event.metaKey || event.altKey) return;
		const step = 0.9; // of the distance a key press (three's dollyIn scales it, as a wheel tick does)
		if (event.key === "+" || event.key === "=") this.controls.dollyIn(step);
		else if (event.key === "-" || event.key === "_") this.controls.dollyOut(step);
		else return;
		event.preventDefault();
	}

	/**
	 * Moves the camera (position and target [x, y, z] in metres, fovDeg; any of them), clamped by
	 * the camera's limits (setCameraLimits). With `durationMs` it eases there over that many
	 * milliseconds, orbit-wise (src/viewer/CameraRig.js), along `easing` (src/viewer/cameraMath.js
	 * EASINGS); a user interaction or another move cancels it. Returns a Promise: true when the
	 * camera is there (at once without a duration), false when the move was cancelled.
	 */
	setCamera({ position, target, fovDeg, durationMs = 0, easing }) {
		try {
			validateCamera({ position, target }, "");
		} catch (error) {
			throw new Error(`setCamera: ${error.message}`);
		}
		return this.cameraRig.moveTo({ position, target, fovDeg }, durationMs, easing);
	}

	/**
	 * The camera's limits, any of minDistance, maxDistance (metres from the target), minPolarAngle,
	 * maxPolarAngle (radians down from straight above), minAzimuthAngle, maxAzimuthAngle (radians);
	 * null gives a limit back to the models' box (distances and polar angle, src/viewer/cameraMath.js
	 * limitsFromBox) or to none (azimuth). The camera moves inside them at once.
	 */
	setCameraLimits(limits) {
		checkLimits(limits, "setCameraLimits");
		const own = { ...this.cameraLimits };
		for (const [name, value] of Object.entries(limits)) {
			if (value === null || value === undefined) delete own[name];
			else own[name] = value;
		}
		this.#applyCameraLimits(own); // throws, changing nothing, for a pair set crossed
		this.cameraLimits = own;
		return this.getCameraLimits();
	}

	/** The limits in force: {minDistance, maxDistance, minPolarAngle, maxPolarAngle, minAzimuthAngle, maxAzimuthAngle}. */
	getCameraLimits() {
		return Object.fromEntries(LIMIT_NAMES.map((name) => [name, this.controls[name]]));
	}

	/** Auto-rotation ({enabled, delayMs, degreesPerSecond}, any of them; src/viewer/CameraRig.js). */
	setAutoRotate(settings) {
		return this.cameraRig.setAutoRotate(settings);
	}

	/**
	 * The limits from the models' box (at the camera's field of view and aspect now) under the
	 * own ones; the camera moves inside them if it is not.
	 */
	#applyCameraLimits(own = this.cameraLimits) {
		const box = this.#modelsBox();
		const view = { fovDeg: this.camera.fov, aspect: this.camera.aspect };
		const auto = box.isEmpty() ? UNLIMITED : limitsFromBox(box.min.toArray(), box.max.toArray(), view);
		const limits = resolveLimits(auto, own, "setCameraLimits");
		Object.assign(this.controls, limits);
		this.cameraLimitsView = `${view.fovDeg} ${view.aspect}`;
		const orbit = orbitOf(this.camera.position.clone().sub(this.controls.target).toArray());
		const inside = clampOrbit(orbit, limits);
		const moved =
			Math.abs(inside.radius - orbit.radius) +
			Math.abs(inside.phi - orbit.phi) +
			Math.abs(inside.theta - orbit.theta);
		if (moved > 1e-12) this.controls.update(); // moves it inside; its "change" renders
	}

	/**
	 * The limits again when the field of view or the aspect has changed since (the framing distance
	 * follows them: a phone turned to landscape, a move to another fovDeg); before every frame.
	 */
	#fitCameraLimits() {
		if (this.cameraLimitsView !== `${this.camera.fov} ${this.camera.aspect}`) this.#applyCameraLimits();
	}

	/**
	 * The quality preset (QUALITY_PRESETS) of every material; it replaces the viewer's knobs, and
	 * each material's own knobs stay on top of it.
	 */
	setQuality(preset) {
		if (!PRESET_NAMES.includes(preset)) {
			throw new Error(`setQuality: unknown preset ${preset}; known: ${PRESET_NAMES.join(", ")}`);
		}
		this.quality = preset;
		this.knobs = {};
		for (const material of this.materials.values()) this.#applyKnobs(material);
		this.requestRender();
	}

	/** Knobs of every material (any of maxLobes, residual, lpcaComponents, families), on top of the preset. */
	setKnobs(knobs) {
		validateKnobs(knobs, "setKnobs");
		Object.assign(this.knobs, knobs);
		for (const material of this.materials.values()) this.#applyKnobs(material);
		this.requestRender();
	}

	/** Knobs of material `id` alone, on top of the preset and the viewer's knobs. */
	setMaterialKnobs(id, knobs) {
		const material = this.materials.get(id);
		if (!material) throw new Error(`setMaterialKnobs: no material ${id}`);
		validateKnobs(knobs, `setMaterialKnobs ${id}`);
		Object.assign(material.knobs, knobs);
		this.#applyKnobs(material);
		this.requestRender();
	}

	/** The canvas size in CSS pixels; the drawing buffer is that times the pixel ratio. */
	setSize(width, height) {
		this.renderer.setSize(width, height, false);
		this.camera.aspect = width / height;
		this.camera.updateProjectionMatrix();
		this.requestRender();
	}

	get width() {
		return this.renderer.getSize(new Vector2()).x;
	}

	get height() {
		return this.renderer.getSize(new Vector2()).y;
	}

	/**
	 * What is under CSS pixel (x, y) of the canvas (origin top-left): {model, slot, material, uv,
	 * materialUv, point} of the nearest model, or every field null (src/viewer/pickModel.js;
	 * issue 16's select event).
	 */
	pick(x, y) {
		const box = this.canvas.getBoundingClientRect?.(); // the picture stretches to the canvas's box
		return pickModel({
			camera: this.camera,
			models: this.models,
			x,
			y,
			width: box?.width || this.width,
			height: box?.height || this.height,
			materialOf: (model, slot) => this.assignments.get(`${model}/${slot}`)?.material ?? null,
		});
	}

	// --- rendering ------------------------------------------------------------------------------

	/**
	 * Starts the accumulation again from the next animation frame (every change calls it), once,
	 * however often it is called before then.
	 */
	requestRender() {
		this.restart = true;
		this.#schedule();
	}

	#schedule() {
		if (this.pending) return;
		this.pending = true;
		requestAnimationFrame(() => {
			this.pending = false;
			this.render();
		});
	}

	/**
	 * Renders one frame now. After a change while interacting: one sample at the governor's render
	 * scale (and preset). Else the next sample of the accumulation (the first after a change or an
	 * interactive frame), until `samples`; then it asks for the next frame while samples are
	 * missing. Either way it shows the mean.
	 */
	render() {
		if (this.contextLost) return;
		const start = performance.now();
		this.#fitCameraLimits();
		this.#fitNearPlane();
		const interactive = this.interacting && this.restart;
		if (interactive) {
			if (this.governor.fast !== this.fastShown) this.#showFast(this.governor.fast);
			this.renderScale = this.governor.scale;
			this.#resizeAccumulator(this.renderScale);
			this.accumulator.reset();
			this.#addSample();
		} else {
			if (this.fastShown) this.#showFast(false);
			this.renderScale = MAX_RENDER_SCALE;
			this.#resizeAccumulator(MAX_RENDER_SCALE);
			if (this.restart || this.mode === "interactive") this.accumulator.reset();
			if (this.accumulator.count < this.samples) this.#addSample();
		}
		this.restart = false;
		this.#display();
		this.accumulator.finish(); // the frame's time includes the GPU's work (SwiftShader: CPU)
		this.lastFrameMs = performance.now() - start;
		this.mode = interactive
			? "interactive"
			: this.accumulator.count < this.samples
				? "refining"
				: "converged";
		if (interactive) {
			this.governor = governFrame(this.governor, { frameMs: this.lastFrameMs, budgetMs: this.frameBudgetMs });
		} else if (this.mode === "refining") {
			this.#schedule();
		}
		this.#rendered();
		if (this.mode === "converged") this.#compileFastTwins();
	}

	/**
	 * Compiles the fast twins' programs while the picture is converged and nothing renders, so
	 * that the governor's first switch to them in the middle of a drag does not stall on shader
	 * compilation (seconds for five materials on SwiftShader). Programs already compiled are
	 * found in three's cache: after the first time this costs a scene traversal.
	 */
	#compileFastTwins() {
		if (this.contextLost || this.fastShown) return;
		this.#showFast(true);
		try {
			this.renderer.compile(this.scene, this.camera);
		} finally {
			this.#showFast(false);
		}
	}

	/**
	 * Accumulates `n` samples now, at full scale and the scene's quality, from sample 0, and shows
	 * their mean: the converged picture, the same on every run. Then goes on as render() does
	 * (up to `samples` if n is fewer).
	 */
	renderSamples(n = this.samples) {
		checkSamples(n, "renderSamples");
		if (this.contextLost) return;
		const start = performance.now();
		this.#fitCameraLimits();
		this.#fitNearPlane();
		if (this.fastShown) this.#showFast(false);
		this.renderScale = MAX_RENDER_SCALE;
		this.#resizeAccumulator(MAX_RENDER_SCALE);
		this.accumulator.reset();
		for (let i = 0; i < n; i++) this.#addSample();
		this.restart = false;
		this.#display();
		this.accumulator.finish();
		this.lastFrameMs = performance.now() - start;
		this.mode = this.accumulator.count < this.samples ? "refining" : "converged";
		if (this.mode === "refining") this.#schedule();
		this.#rendered();
	}

	/**
	 * The accumulation's mean: {width, height, count, data}, linear radiance (no tone mapping)
	 * premultiplied by coverage over a transparent background, RGBA, rows from the top, in a
	 * Float32Array (for benchmarks and tests; renderSamples(n) first for n samples).
	 */
	readMean() {
		return this.accumulator.readMean();
	}

	/** Shows the mean over the background (transparent: premultiplied alpha on the canvas). */
	#display() {
		this.accumulator.display(this.scene.background, { transparent: this.background === "transparent" });
	}

	/** The near plane at a hundredth of the distance to the orbit target (NEAR_PLANE_M). */
	#fitNearPlane() {
		const distance = this.camera.position.distanceTo(this.controls.target);
		const near = Math.min(NEAR_PLANE_M.max, Math.max(NEAR_PLANE_M.min, distance / 100));
		if (near === this.camera.near) return;
		this.camera.near = near;
		this.camera.updateProjectionMatrix();
	}

	/** The next sample of the accumulation: the shared sample index, the camera jittered by it. */
	#addSample() {
		const i = this.accumulator.count;
		this.sampleUniform.value = i;
		if (this.environmentSettings) this.environment.setSample(i);
		this.#updateShadows();
		const jittered = i > 0 && this.jitter;
		if (jittered) {
			const { width, height } = this.accumulator;
			const [x, y] = jitter(i);
			this.camera.setViewOffset(width, height, x, y, width, height);
		}
		try {
			this.accumulator.add(this.scene, this.camera);
		} finally {
			if (jittered) this.camera.clearViewOffset();
		}
	}

	/** The shadow maps and the contact shadow, when a light or a model has changed since. */
	#updateShadows() {
		if (this.shadowsDirty) {
			this.renderer.shadowMap.needsUpdate = true; // the next render draws them, once
			this.shadowsDirty = false;
		}
		// A contact shadow of intensity 0 is not drawn: its update waits until it is shown.
		if (this.contactShadowDirty && this.contactShadow.intensity > 0) {
			const roots = [...this.models.values()].map((m) => m.root);
			this.contactShadow.update(this.renderer, this.scene, roots);
			this.contactShadowDirty = false;
		}
	}

	/** The accumulator at `scale` × the drawing buffer (a new size starts it again). */
	#resizeAccumulator(scale) {
		const buffer = this.renderer.getDrawingBufferSize(new Vector2());
		this.accumulator.setSize(
			Math.max(1, Math.round(buffer.x * scale)),
			Math.max(1, Math.round(buffer.y * scale)),
		);
	}

	#rendered() {
		const detail = { frameMs: this.lastFrameMs, samples: this.accumulator.count, mode: this.mode };
		this.dispatchEvent(new CustomEvent("render", { detail }));
	}

	/** Samples per pixel to accumulate while nothing changes (1 … MAX_SAMPLES). */
	setSamples(n) {
		checkSamples(n, "setSamples");
		this.samples = n;
		// The mean so far stays (it is a running mean); more samples go on from it, fewer start again.
		if (this.accumulator.count > n) this.requestRender();
		else if (!this.interacting && this.accumulator.count < n) this.#schedule();
	}

	/** The frame time the governor aims at while interacting, in milliseconds (1 … 1000). */
	setFrameBudget(ms) {
		if (typeof ms !== "number" || !(ms >= MIN_FRAME_BUDGET_MS && ms <= MAX_FRAME_BUDGET_MS)) {
			throw new Error(
				`setFrameBudget: ${ms} ms is not a number from ${MIN_FRAME_BUDGET_MS} to ${MAX_FRAME_BUDGET_MS}`,
			);
		}
		this.frameBudgetMs = ms;
	}

	/**
	 * Whether the user is interacting (the orbit controls call it; scripts may too): the frames
	 * of changes are then the governor's. A press that changes nothing leaves the accumulation
	 * going; when the interaction ends, the scale returns to 1 and the accumulation starts again.
	 */
	setInteracting(interacting) {
		clearTimeout(this.interactionTimer);
		const on = Boolean(interacting);
		if (on === this.interacting) return;
		this.interacting = on;
		if (on) return;
		// The next interaction starts where this one's scale ended, at the scene's quality.
		this.governor = initialGovernor(this.governor.scale);
		if (this.mode === "interactive" || this.fastShown) this.requestRender();
	}

	/** The device pixel ratio: the drawing buffer is the CSS size times it (screenshots stay at 1). */
	setPixelRatio(ratio) {
		this.renderer.setPixelRatio(checkPixelRatio(ratio, "setPixelRatio"));
		this.requestRender();
	}

	/**
	 * The encoded file (a Uint8Array) of the mean of `samples` fresh samples at exactly width ×
	 * height pixels. `mimeType` "image/png", "image/jpeg" or "image/webp" with `quality` 0…1 (as
	 * canvas.toBlob); `bitDepth` 16 (PNG only): the display pass read from a float target, not the
	 * 8-bit canvas; `transparent`: this shot over no background (alpha is the coverage), the
	 * background set back after (issue 17, "Screenshot parity"; src/viewer/encodeImage.js).
	 */
	async screenshot({
		width = this.width,
		height = this.height,
		samples = this.samples,
		mimeType = "image/png",
		quality,
		bitDepth = 8,
		transparent = false,
	} = {}) {
		checkSamples(samples, "screenshot");
		checkScreenshotOptions({ mimeType, quality, bitDepth, transparent });
		// A lost context draws nothing: toDataURL would give a blank picture without an error.
		if (this.contextLost || this.renderer.getContext().isContextLost()) {
			throw Object.assign(
				new Error("screenshot: the WebGL context is lost; try again after the contextrestored event"),
				{ code: "context-lost" },
			);
		}
		const old = {
			width: this.width,
			height: this.height,
			pixelRatio: this.renderer.getPixelRatio(),
			background: this.background,
		};
		// At pixel ratio 1, so a device pixel ratio of 2 does not double the picture (embed.html).
		const resize = width !== old.width || height !== old.height || old.pixelRatio !== 1;
		if (resize) {
			this.renderer.setPixelRatio(1);
			this.setSize(width, height);
		}
		if (transparent) {
			this.background = "transparent";
			this.#applyBackground();
		}
		let result;
		try {
			this.renderSamples(samples);
			// Same task as the render: no preserved drawing buffer needed.
			result =
				bitDepth === 16
					? displayPixels(this.accumulator, this.scene.background, {
							transparent: this.background === "transparent",
						})
					: dataUrlBytes(this.canvas.toDataURL(mimeType, quality), mimeType);
		} finally {
			if (transparent) {
				this.background = old.background;
				this.#applyBackground();
				this.requestRender();
			}
			if (resize) {
				this.renderer.setPixelRatio(old.pixelRatio);
				this.setSize(old.width, old.height);
			}
		}
		if (bitDepth === 8) return result;
		const straight = toRgba16(result.data, result.width, result.height, {
			premultiplied: transparent || old.background === "transparent",
		});
		return encodePng16(result.width, result.height, straight);
	}

	getStats() {
		const info = this.renderer.info;
		const count = this.accumulator.count;
		return {
			frameMs: this.lastFrameMs,
			samples: count,
			targetSamples: this.samples,
			renderScale: this.renderScale,
			mode: this.mode === "interactive" ? "interactive" : count < this.samples ? "refining" : "converged",
			interactionQuality: this.governor.fast ? "fast" : this.quality,
			frameBudgetMs: this.frameBudgetMs,
			pixelRatio: this.renderer.getPixelRatio(),
			accumulation: this.accumulator.type,
			lights: this.lights.length,
			environment: this.environmentSettings
				? {
						lights: this.#environmentLights().count,
						sampling: this.environment.sampling,
						width: this.environment.map?.width ?? 0,
						height: this.environment.map?.height ?? 0,
						...this.environment.timings,
					}
				: null,
			materials: this.materials.size,
			models: this.models.size,
			bytesLoaded: this.bytesLoaded,
			triangles: this.accumulator.triangles,
			programs: info.programs?.length ?? 0,
		};
	}

	/**
	 * A "progress" event: `loaded` of `total` bytes of task `key` (a model, a material, the
	 * environment), and `totalProgress`, one figure from 0 to 1 for the whole scene load that never
	 * goes down (src/viewer/ProgressTracker.js; issue 16), or for this task alone outside one.
	 */
	progress(loaded, total, key = "load") {
		const tracker = this.loadTracker ?? new ProgressTracker();
		const totalProgress = tracker.update(key, loaded, total);
		this.dispatchEvent(new CustomEvent("progress", { detail: { loaded, total, totalProgress } }));
	}

	/** Task `key` of the scene load is done (cached and shared files make no progress of their own). */
	#taskDone(key) {
		if (!this.loadTracker) return;
		const before = this.loadTracker.value;
		const totalProgress = this.loadTracker.finish(key);
		if (totalProgress > before) {
			this.dispatchEvent(new CustomEvent("progress", { detail: { loaded: 0, total: 0, totalProgress } }));
		}
	}

	reportError(error) {
		this.dispatchEvent(new CustomEvent("error", { detail: { message: error.message } }));
	}

	dispose() {
		clearTimeout(this.interactionTimer);
		this.cameraRig.dispose();
		this.clear();
		this.environmentLoad?.abort(new Error("the viewer is disposed"));
		this.environment.dispose();
		this.contactShadow.dispose();
		this.accumulator.dispose();
		this.controls.dispose();
		this.renderer.dispose();
	}
}

/**
 * three's WebGL2 renderer on `canvas`, or an Error with code "no-webgl" that says so in words a
 * shopper understands (issue 16: without WebGL2 the pages show it instead of loading forever).
 */
function createRenderer(canvas) {
	try {
		return new WebGLRenderer({ canvas, antialias: false, alpha: true });
	} catch (error) {
		throw Object.assign(
			new Error(
				`This browser or device cannot show the 3D viewer: it needs WebGL 2 (${error.message}). Turn on hardware acceleration, or try another browser.`,
				{ cause: error },
			),
			{ code: "no-webgl" },
		);
	}
}

function checkSamples(n, where) {
	if (!Number.isInteger(n) || n < 1 || n > MAX_SAMPLES) {
		throw new Error(`${where}: samples ${n} is not a whole number from 1 to ${MAX_SAMPLES}`);
	}
}

function checkPixelRatio(ratio, where) {
	if (typeof ratio !== "number" || !(ratio > 0 && ratio <= MAX_PIXEL_RATIO)) {
		throw new Error(`${where}: pixel ratio ${ratio} is not a number above 0 and at most ${MAX_PIXEL_RATIO}`);
	}
	return ratio;
}

/** The filter knobs among `knobs`. */
function filterKnobs(knobs) {
	return Object.fromEntries(FILTER_KNOBS.filter((k) => knobs[k] !== undefined).map((k) => [k, knobs[k]]));
}

function applyEdits(instance, edits) {
	if (edits.tint) instance.tint = new Color(...edits.tint);
	if (edits.roughnessScale !== undefined) instance.roughnessScale = edits.roughnessScale;
	if (edits.residualStrength !== undefined) instance.residualStrength = edits.residualStrength;
}

/** Frees a model's geometries and its own (glTF) materials and their textures. */
function disposeModel(model) {
	model.root.traverse((object) => {
		if (!object.isMesh) return;
		object.geometry.dispose();
		const original = object.userData.original;
		if (!original) return;
		for (const value of Object.values(original)) if (value?.isTexture) value.dispose();
		original.dispose();
	});
}
