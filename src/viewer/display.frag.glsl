// Shows an accumulation's mean (src/viewer/Accumulator.js) on the canvas with the renderer's tone
// mapping and output colour space (three adds toneMapping() and linearToOutputTexel() to a
// ShaderMaterial that is toneMapped).
//
// The samples are rendered over a transparent background, so the mean's alpha is the pixel's
// coverage by the scene. The covered part is tone mapped (its mean radiance, un-premultiplied)
// and blended over the background in output colour, as three clears the canvas with the
// background colour as it is, not tone mapped: background pixels and one-sample frames stay
// what a direct render to the canvas gives.
// GLSL3 ShaderMaterials declare their own output (three defines gl_FragColor only for GLSL1).
layout(location = 0) out highp vec4 pc_fragColor;
#define gl_FragColor pc_fragColor

uniform sampler2D meanTexture;
uniform vec2 outputSize; // the canvas's drawing buffer, in pixels
uniform bool scaled; // the mean is smaller than the canvas (the governor's render scale)
uniform vec3 background; // in output colour (sRGB)
uniform bool transparent; // no background: alpha is the coverage, colour premultiplied by it

void main() {
	vec4 mean = scaled ? texture(meanTexture, gl_FragCoord.xy / outputSize)
		: texelFetch(meanTexture, ivec2(gl_FragCoord.xy), 0);
	float coverage = clamp(mean.a, 0.0, 1.0);
	gl_FragColor = vec4(mean.a > 0.0 ? mean.rgb / mean.a : vec3(0.0), 1.0);
	#include <tonemapping_fragment>
	#include <colorspace_fragment>
	gl_FragColor = transparent ? vec4(gl_FragColor.rgb * coverage, coverage)
		: vec4(mix(background, gl_FragColor.rgb, coverage), 1.0);
}
