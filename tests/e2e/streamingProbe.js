import { Viewer } from "../../src/viewer/Viewer.js";

// Streaming probe page (tests/e2e/streaming.test.js): a bare Viewer on a 160 × 120 canvas, 4
// samples a pixel, nothing loaded; the test drives window.spmmViewer itself (the demo scene), so
// that what it measures is the viewer's loading, not a page's.
const viewer = new Viewer(document.getElementById("probe"), { width: 160, height: 120 });
viewer.setSamples(4);
window.spmmViewer = viewer;
window.demoScene = fetch("/scenes/demo.json").then((r) => r.json());
