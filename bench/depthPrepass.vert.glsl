// The depth pre-pass (bench/DepthPrepass.js, issue 18): gl_Position exactly as
// shaders/spmm.vert.glsl computes it, so that the SPMM pass's depth equals the one written here.
invariant gl_Position;

void main() {
	vec4 world = modelMatrix * vec4(position, 1.0);
	vec4 mvPosition = viewMatrix * world;
	gl_Position = projectionMatrix * mvPosition;
}
