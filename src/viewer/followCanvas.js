// The viewer follows its canvas (issue 13: the app ignored the device pixel ratio and window
// resizes): the drawing buffer is the canvas's CSS box times window.devicePixelRatio, kept so as
// the box resizes (a ResizeObserver: window resizes, layout, the URL's fixed size) and as the
// ratio changes (browser zoom, a window moved to another screen). A scene's canvas size, which
// loadScene applies, gives way to the box. Shared by the app and the embed.

/**
 * The highest device pixel ratio drawn at (issue 16: "the device pixel ratio, capped"): phones
 * reach 3 to 3.5, where 3 already puts a drawing-buffer pixel under every pixel the eye tells
 * apart at arm's length; above it the cost grows as its square for nothing seen. While the camera
 * moves the frame governor lowers the render scale further to keep the frame budget
 * (src/viewer/frameGovernor.js).
 */
export const MAX_DEVICE_PIXEL_RATIO = 3;

/** Keeps `viewer`'s size and pixel ratio those of `canvas`; returns a function that stops it. */
export function followCanvas(viewer, canvas) {
	const followRatio = () => {
		const ratio = Math.min(window.devicePixelRatio || 1, MAX_DEVICE_PIXEL_RATIO);
		if (ratio !== viewer.renderer.getPixelRatio()) viewer.setPixelRatio(ratio);
	};
	const fit = () => {
		followRatio();
		const box = canvas.getBoundingClientRect();
		const width = Math.max(1, Math.round(box.width));
		const height = Math.max(1, Math.round(box.height));
		if (width !== viewer.width || height !== viewer.height) viewer.setSize(width, height);
	};
	// The device-pixel box changes with the ratio too (a zoom, another screen, an emulated device
	// whose ratio matchMedia's change event does not report); browsers without it observe the CSS box.
	const observer = new ResizeObserver(fit);
	try {
		observer.observe(canvas, { box: "device-pixel-content-box" });
	} catch {
		observer.observe(canvas);
	}
	viewer.addEventListener("loaded", fit);
	window.addEventListener("resize", fit);

	let media;
	const watchRatio = () => {
		followRatio();
		media?.removeEventListener("change", watchRatio);
		media = window.matchMedia(`(resolution: ${window.devicePixelRatio || 1}dppx)`);
		media.addEventListener("change", watchRatio);
	};
	watchRatio();
	return () => {
		observer.disconnect();
		viewer.removeEventListener("loaded", fit);
		window.removeEventListener("resize", fit);
		media?.removeEventListener("change", watchRatio);
	};
}
