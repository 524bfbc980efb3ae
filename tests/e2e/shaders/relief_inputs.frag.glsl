// Relief test's input pass (tests/e2e/relief.test.js): with spmm.vert.glsl and the same mesh and
// camera as the SPMMMaterial render, what spmm.frag.glsl's main computes before it marches: the
// interpolated uv and the view direction in the material frame (the same lines as main's). It
// measures how closely the test's geometry recovers them; the values under test come from the
// real shader. RELIEF_OUTPUT 0: (uv, 0, 1); 1: (wo, 1).
layout(location = 0) out highp vec4 pc_fragColor;

in vec2 vUv;
in vec3 vWorldPosition;
in vec3 vWorldNormal;
in vec4 vWorldTangent;

void main() {
	vec3 n = normalize(vWorldNormal);
	vec3 t = normalize(vWorldTangent.xyz - n * dot(n, vWorldTangent.xyz));
	vec3 b = cross(n, t) * vWorldTangent.w;
	mat3 toLocal = transpose(mat3(t, b, n));
	vec3 wo = toLocal * normalize(cameraPosition - vWorldPosition);
#if RELIEF_OUTPUT == 0
	pc_fragColor = vec4(vUv, 0.0, 1.0);
#else
	pc_fragColor = vec4(wo, 1.0);
#endif
}
