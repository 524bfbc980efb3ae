import { WebGLRenderer } from "three";
import { renderTexelSelectProbes } from "./harness/renderTexelSelectProbes.js";

// Texel selection probe harness page: the browser tests call
// window.runTexelSelectProbes(pyramid, inputs, mode). JSON carries no NaN or infinity, so the
// reference writes them as the strings "NaN", "Infinity" and "-Infinity"; Number() reads them
// back here, and the float texture holds them as they are.
const renderer = new WebGLRenderer({ canvas: document.getElementById("probe") });

const decode = (rows) => rows.map((row) => row.map((v) => (typeof v === "string" ? Number(v) : v)));

window.runTexelSelectProbes = (pyramid, inputs, mode) =>
	Array.from(renderTexelSelectProbes(renderer, pyramid, decode(inputs), mode));
window.texelSelectProbeReady = true;
