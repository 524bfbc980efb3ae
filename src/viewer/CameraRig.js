import { Vector3 } from "three";
import { clampOrbit, DEFAULT_EASING, EASINGS, interpolateCamera, orbitOf } from "./cameraMath.js";

/**
 * OrbitControls' damping at 60 frames a second: the share of the remaining turn applied a frame.
 * The rig scales it by the frame's duration (1 − (1 − f)^(60·dt)), so that the glide after a
 * release lasts as long at 15 frames a second (SwiftShader, phones at DPR 3) as at 60; the
 * distance it glides is the same either way (the shares sum to the whole turn).
 */
export const DAMPING_FACTOR = 0.1;
/**
 * model-viewer's auto-rotate defaults (modelviewer.dev, attributes auto-rotate-delay and
 * rotation-per-second): 3000 ms after the last interaction, π/32 rad (5.625°) a second.
 */
export const DEFAULT_AUTO_ROTATE = Object.freeze({
	enabled: false,
	delayMs: 3000,
	degreesPerSecond: 180 / 32,
});
/** The longest an animated move may take, in milliseconds. */
export const MAX_DURATION_MS = 60_000;
/**
 * A damped turn left under this (radians; a tenth of a pixel of a 30° view 600 pixels high, whose
 * last step a frame would be a hundredth) or a pan under this share of the distance is not
 * travelled: the camera stops there rather than creeping on, exactly still, and the accumulation
 * converges on it.
 */
const SETTLE = 1e-4;
/** A camera that moved less than this share of its distance has not moved (three's float round trips). */
const STILL = 1e-10;
/** The longest frame an auto-rotation or a glide steps over, in ms (a tab in the background). */
const MAX_STEP_MS = 250;
const UP = new Vector3(0, 1, 0);

/**
 * Drives an OrbitControls between frames (issue 16): the damped glide after a drag, animated
 * moves (moveTo) and auto-rotation (setAutoRotate). It owns no renderer: it steps the camera in
 * animation frames of its own while something moves, calls `requestRender` when the camera
 * changed (the viewer then starts its accumulation again), and stops when the camera is still,
 * dropping the last sub-pixel remainder of a glide so that the camera is exactly still and the
 * accumulation converges as without damping.
 *
 * `onMotion(moving)` says when the camera starts and stops moving, by the user's hand or by the
 * rig (the viewer treats both as an interaction: the frame governor's frames). A user interaction
 * (the controls' "start") cancels a move and pauses auto-rotation until `delayMs` after it ends.
 *
 * `clock` (tests): {now, requestFrame, cancelFrame, setTimeout, clearTimeout}, the browser's by default.
 */
export class CameraRig {
	#clock;
	#frame = null; // the pending animation frame's id
	#timer = null; // the auto-rotation's wake-up
	#lastTime = null; // of the previous step, ms
	#move = null; // {from, to, goal, start, durationMs, ease, resolve}
	#autoRotate = { ...DEFAULT_AUTO_ROTATE };
	#idleSince; // ms: when the last interaction or move ended (auto-rotation waits delayMs after it)
	#blocked = false; // auto-rotation is against an azimuth limit: off until the next interaction
	#dragging = false;
	#moving = false;
	#userGlide = false; // the motion is the user's (a drag or its glide), not a move or auto-rotation
	#still = { position: new Vector3(), target: new Vector3(), quaternion: null, fov: 0 };
	#listeners;

	constructor(controls, { requestRender, onMotion = () => {}, clock = browserClock() }) {
		this.controls = controls;
		this.camera = controls.object;
		this.requestRender = requestRender;
		this.onMotion = onMotion;
		this.#clock = clock;
		this.#idleSince = clock.now();
		this.#still.quaternion = this.camera.quaternion.clone();
		controls.enableDamping = true;
		controls.dampingFactor = DAMPING_FACTOR;
		this.#listeners = {
			start: () => {
				this.#dragging = true;
				this.#userGlide = true;
				this.#cancelMove(false);
				this.#blocked = false;
				this.#setMoving(true);
				this.#wake();
			},
			end: () => {
				this.#dragging = false;
				this.#idleSince = this.#clock.now();
				this.#wake();
			},
		};
		controls.addEventListener("start", this.#listeners.start);
		controls.addEventListener("end", this.#listeners.end);
		this.#keep();
	}

	/** Whether the camera is moving (dragged, gliding, in a move or auto-rotating). */
	get moving() {
		return this.#moving;
	}

	/** What moves the camera now, in model-viewer's words: "user-interaction", "automatic" or "none". */
	get source() {
		if (this.#userGlide && this.#moving) return "user-interaction";
		return this.#move || this.#rotating(this.#clock.now()) ? "automatic" : "none";
	}

	/** The auto-rotation's settings: {enabled, delayMs, degreesPerSecond}. */
	getAutoRotate() {
		return { ...this.#autoRotate };
	}

	/**
	 * Auto-rotation about the target, `degreesPerSecond` (negative: the other way; the azimuth
	 * grows with positive values), from `delayMs` after it is enabled or the last interaction ends;
	 * any subset. It stops while the user interacts and at an azimuth limit.
	 */
	setAutoRotate({ enabled, delayMs, degreesPerSecond } = {}) {
		const next = { ...this.#autoRotate };
		if (enabled !== undefined) {
			if (typeof enabled !== "boolean")
				throw new Error(`setAutoRotate: enabled ${enabled} is not true or false`);
			next.enabled = enabled;
		}
		if (delayMs !== undefined) {
			if (typeof delayMs !== "number" || !(delayMs >= 0 && delayMs <= 3_600_000))
				throw new Error(`setAutoRotate: delayMs ${delayMs} is not a number from 0 to 3600000 (ms)`);
			next.delayMs = delayMs;
		}
		if (degreesPerSecond !== undefined) {
			if (typeof degreesPerSecond !== "number" || !(Math.abs(degreesPerSecond) <= 3600))
				throw new Error(
					`setAutoRotate: degreesPerSecond ${degreesPerSecond} is not a number from −3600 to 3600`,
				);
			next.degreesPerSecond = degreesPerSecond;
		}
		if (next.enabled && !this.#autoRotate.enabled) this.#idleSince = this.#clock.now();
		this.#autoRotate = next;
		this.#blocked = false;
		this.#clock.clearTimeout(this.#timer);
		this.#timer = null;
		if (next.enabled) this.#wakeForRotation();
		return this.getAutoRotate();
	}

	/**
	 * Moves the camera to `position` and `target` ([x, y, z], metres; absent: where they are) and
	 * field of view `fovDeg`, clamped by the controls' limits. Without `durationMs` at once; with it,
	 * eased (`easing`, one of EASINGS of src/viewer/cameraMath.js; ease-in-out by default) over that
	 * many milliseconds, orbit-wise about a target that moves linearly, ending exactly where the move
	 * at once would. Resolves true when the move ends, false when a user interaction, another move or
	 * dispose cancels it. Any glide stops first.
	 */
	moveTo({ position, target, fovDeg }, durationMs = 0, easing = DEFAULT_EASING) {
		if (typeof durationMs !== "number" || !(durationMs >= 0 && durationMs <= MAX_DURATION_MS)) {
			throw new Error(`setCamera: durationMs ${durationMs} is not a number from 0 to ${MAX_DURATION_MS}`);
		}
		if (!Object.hasOwn(EASINGS, easing)) {
			throw new Error(`setCamera: easing ${easing} is not one of ${Object.keys(EASINGS).join(", ")}`);
		}
		this.#cancelMove(false);
		this.#stopGlide();
		this.#userGlide = false;
		const goal = { position, target, fovDeg };
		if (durationMs === 0) {
			this.#place(goal);
			this.#keep();
			this.requestRender();
			return Promise.resolve(true);
		}
		const from = this.#state(this.camera.position, this.controls.target, this.camera.fov);
		const to = this.#state(
			position ? new Vector3().fromArray(position) : this.camera.position,
			target ? new Vector3().fromArray(target) : this.controls.target,
			fovDeg || this.camera.fov,
		);
		to.orbit = clampOrbit(to.orbit, this.controls);
		return new Promise((resolve) => {
			this.#move = { from, to, goal, start: this.#clock.now(), durationMs, ease: EASINGS[easing], resolve };
			// The motion starts with the move, even one whose first frame comes after its end (a slow
			// machine): a camerastart and a camerastop bracket every animated move (issue 17).
			this.#setMoving(true);
			this.#wake();
		});
	}

	/** Stops the animation frames, timers and listeners; a move in progress resolves false. */
	dispose() {
		this.#cancelMove(false);
		this.#clock.cancelFrame(this.#frame);
		this.#clock.clearTimeout(this.#timer);
		this.#frame = null;
		this.#timer = null;
		this.controls.removeEventListener("start", this.#listeners.start);
		this.controls.removeEventListener("end", this.#listeners.end);
	}

	// --- stepping ---------------------------------------------------------------------------------

	#wake() {
		if (this.#frame !== null) return;
		this.#clock.clearTimeout(this.#timer);
		this.#timer = null;
		this.#frame = this.#clock.requestFrame(() => this.#step());
	}

	/** One frame: the move or the auto-rotation, then the controls' damped update; goes on while anything moves. */
	#step() {
		this.#frame = null;
		const now = this.#clock.now();
		const dt = this.#lastTime === null ? 1 / 60 : Math.min(now - this.#lastTime, MAX_STEP_MS) / 1000;
		this.#lastTime = now;
		const rotating = !this.#move && this.#rotating(now);
		const landed = this.#move !== null && this.#stepMove(now);
		if (rotating) this.#turn(((this.#autoRotate.degreesPerSecond * Math.PI) / 180) * dt);
		if (!landed) {
			// Damping at the frame's duration, back to the nominal factor for the controls' own updates.
			this.controls.dampingFactor = 1 - (1 - DAMPING_FACTOR) ** (dt * 60);
			this.controls.update();
			this.controls.dampingFactor = DAMPING_FACTOR;
		}
		const gliding = this.#settleGlide();
		const changed = this.#changed();
		const going = this.#dragging || gliding || this.#move !== null || (rotating && changed);
		const moving = this.#dragging || this.#move !== null || (changed && going);
		// A motion starts before its first change and stops after its last (issue 17's camera events).
		if (moving) this.#setMoving(true);
		if (changed) {
			this.#keep();
			this.requestRender();
		} else {
			this.#restore(); // undo float round-off of the update: the accumulation's camera stays exact
		}
		if (rotating && !changed) this.#blocked = true; // against an azimuth limit
		if (!moving) this.#setMoving(false);
		if (!this.#moving) this.#userGlide = false;
		if (going) {
			this.#frame = this.#clock.requestFrame(() => this.#step());
		} else {
			this.#lastTime = null;
			this.#wakeForRotation();
		}
	}

	/** The move's camera at `now`; true when it has landed (placed exactly as the move at once would). */
	#stepMove(now) {
		const move = this.#move;
		const s = (now - move.start) / move.durationMs;
		if (s >= 1) {
			this.#place(move.goal);
			this.#move = null;
			this.#idleSince = now;
			move.resolve(true);
			return true;
		}
		const c = interpolateCamera(move.from, move.to, move.ease(s), this.controls);
		this.camera.position.fromArray(c.position);
		this.controls.target.fromArray(c.target);
		if (c.fovDeg !== this.camera.fov) {
			this.camera.fov = c.fovDeg;
			this.camera.updateProjectionMatrix();
		}
		return false;
	}

	/** Turns the camera by `angle` radians of azimuth about the target's vertical. */
	#turn(angle) {
		const offset = this.camera.position.clone().sub(this.controls.target).applyAxisAngle(UP, angle);
		this.camera.position.copy(this.controls.target).add(offset);
	}

	#rotating(now) {
		const a = this.#autoRotate;
		return (
			a.enabled && !this.#blocked && !this.#dragging && !this.#move && now - this.#idleSince >= a.delayMs
		);
	}

	/** Wakes the frames when the auto-rotation's delay has passed (a timer until then). */
	#wakeForRotation() {
		const a = this.#autoRotate;
		if (!a.enabled || this.#blocked || this.#dragging || this.#frame !== null || this.#timer !== null) return;
		const wait = this.#idleSince + a.delayMs - this.#clock.now();
		if (wait <= 0) this.#wake();
		else
			this.#timer = this.#clock.setTimeout(() => {
				this.#timer = null;
				this.#wakeForRotation();
			}, wait);
	}

	// --- the controls' damped remainder (OrbitControls r187's _sphericalDelta and _panOffset) ------

	/** Drops a remainder under SETTLE; whether one is left. */
	#settleGlide() {
		const { _sphericalDelta: turn, _panOffset: pan } = this.controls;
		const distance = this.camera.position.distanceTo(this.controls.target);
		const left =
			Math.abs(turn.theta) >= SETTLE || Math.abs(turn.phi) >= SETTLE || pan.length() >= SETTLE * distance;
		if (!left) this.#stopGlide();
		return left;
	}

	#stopGlide() {
		this.controls._sphericalDelta.set(0, 0, 0);
		this.controls._panOffset.set(0, 0, 0);
	}

	// --- the still camera ---------------------------------------------------------------------------

	#place({ position, target, fovDeg }) {
		if (position) this.camera.position.fromArray(position);
		if (target) this.controls.target.fromArray(target);
		if (fovDeg) this.camera.fov = fovDeg;
		this.camera.updateProjectionMatrix();
		this.controls.update();
	}

	/** The camera now is the still one: what later steps compare with. */
	#keep() {
		this.#still.position.copy(this.camera.position);
		this.#still.target.copy(this.controls.target);
		this.#still.quaternion.copy(this.camera.quaternion);
		this.#still.fov = this.camera.fov;
	}

	#changed() {
		const s = this.#still;
		const tolerance = (STILL * Math.max(s.position.distanceTo(s.target), 1e-6)) ** 2;
		return (
			this.camera.fov !== s.fov ||
			this.camera.position.distanceToSquared(s.position) > tolerance ||
			this.controls.target.distanceToSquared(s.target) > tolerance
		);
	}

	#restore() {
		this.camera.position.copy(this.#still.position);
		this.controls.target.copy(this.#still.target);
		this.camera.quaternion.copy(this.#still.quaternion);
	}

	#setMoving(moving) {
		if (moving === this.#moving) return;
		this.#moving = moving;
		this.onMotion(moving);
	}

	#cancelMove(done) {
		const move = this.#move;
		if (!move) return;
		this.#move = null;
		this.#idleSince = this.#clock.now();
		move.resolve(done);
	}

	/** {target, orbit, fovDeg} of a camera at `position` looking at `target`. */
	#state(position, target, fovDeg) {
		return {
			target: target.toArray(),
			orbit: orbitOf(position.clone().sub(target).toArray()),
			fovDeg,
		};
	}
}

function browserClock() {
	return {
		now: () => performance.now(),
		requestFrame: (callback) => requestAnimationFrame(callback),
		cancelFrame: (id) => id !== null && cancelAnimationFrame(id),
		setTimeout: (callback, ms) => setTimeout(callback, ms),
		clearTimeout: (id) => clearTimeout(id),
	};
}
