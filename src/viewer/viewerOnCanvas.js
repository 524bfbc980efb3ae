import { MAX_DEVICE_PIXEL_RATIO } from "./followCanvas.js";
import { Viewer } from "./Viewer.js";

/**
 * A Viewer on `canvas`, sized to `box` (its CSS box by default) at the device pixel ratio, for the
 * pages and the element, which then follow the box (src/viewer/followCanvas.js). Throws the
 * Viewer's Error, code "no-webgl" without WebGL2 (issue 16), for the caller to show.
 */
export function viewerOnCanvas(canvas, box = canvas.getBoundingClientRect()) {
	return new Viewer(canvas, {
		width: Math.max(1, Math.round(box.width)),
		height: Math.max(1, Math.round(box.height)),
		pixelRatio: Math.min(window.devicePixelRatio || 1, MAX_DEVICE_PIXEL_RATIO),
	});
}
