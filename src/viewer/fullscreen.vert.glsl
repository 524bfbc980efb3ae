// The vertex shader of the accumulation's full-screen passes (src/viewer/Accumulator.js): three's
// FullScreenQuad gives one triangle already in clip space; the fragment shaders read by
// gl_FragCoord, so nothing else is passed on.
void main() {
	gl_Position = vec4(position.xy, 0.0, 1.0);
}
