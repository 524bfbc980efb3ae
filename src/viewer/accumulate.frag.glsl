// One step of the running mean of an accumulation (src/viewer/Accumulator.js):
// mean_n = mean_{n-1} + (x - mean_{n-1}) / n, texel for texel, from one float target into the
// other (ping-pong), so no blending is needed and the mean stays exact to float precision.
// Sample 1 is copied as it is, so a one-sample mean is the sample, bit for bit.
// GLSL3 ShaderMaterials declare their own output (three defines gl_FragColor only for GLSL1).
layout(location = 0) out highp vec4 pc_fragColor;
#define gl_FragColor pc_fragColor

uniform sampler2D previousMean;
uniform sampler2D newSample;
uniform float sampleCount; // n, the samples in the mean after this step (1, 2, …)

void main() {
	ivec2 texel = ivec2(gl_FragCoord.xy);
	vec4 x = texelFetch(newSample, texel, 0);
	if (sampleCount <= 1.0) {
		gl_FragColor = x;
		return;
	}
	vec4 previous = texelFetch(previousMean, texel, 0);
	gl_FragColor = previous + (x - previous) / sampleCount;
}
