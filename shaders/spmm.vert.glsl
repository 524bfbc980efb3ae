// SPMMMaterial vertex stage: world-space position and tangent frame for the fragment stage.
in vec4 tangent; // from BufferGeometry.computeTangents or the model (MikkTSpace)

#include <common>
#include <shadowmap_pars_vertex>

uniform vec2 spmmUvScale; // repeats of the material sample per unit of the mesh's uv

out vec2 vUv;
out vec3 vWorldPosition;
out vec3 vWorldNormal;
out vec4 vWorldTangent;

// The benchmark's depth pre-pass (bench/depthPrepass.vert.glsl, issue 18) writes the depth this pass tests against
// with less-or-equal: the same expression, invariant in both, gives the same depth to the bit.
invariant gl_Position;

void main() {
	vec4 world = modelMatrix * vec4(position, 1.0);
	vUv = uv * spmmUvScale;
	vWorldPosition = world.xyz;
	vWorldNormal = normalize(mat3(modelMatrix) * normal);
	vWorldTangent = vec4(normalize(mat3(modelMatrix) * tangent.xyz), tangent.w);
	vec4 mvPosition = viewMatrix * world;
	gl_Position = projectionMatrix * mvPosition;
	// three's shadow coordinates of the directional lights that cast shadows (issue 15): its chunk
	// reads worldPosition, mvPosition and the view-space normal under these names.
	vec4 worldPosition = world;
	vec3 transformedNormal = normalMatrix * normal;
#include <shadowmap_vertex>
}
