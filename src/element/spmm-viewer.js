// The package entry of <spmm-viewer> (issue 16; docs/element.md): importing it defines the element.
//
//     <script type="module" src="spmm-viewer.js"></script>
//     <spmm-viewer src="scenes/demo.json" camera-orbit="40deg 70deg auto" shadow-intensity="0.7"></spmm-viewer>
import { defineSpmmViewer, SpmmViewerElement } from "./SpmmViewerElement.js";

defineSpmmViewer();

export { SpmmViewerElement };
