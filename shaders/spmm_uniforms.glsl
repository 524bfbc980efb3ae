// The packed material's textures (layouts in spmm.core.packed_layout and docs/format.md).
// Integer textures are read with texelFetch only: GLSL ES 3.00 cannot filter them. The texels,
// lobes and lpca textures are atlases of every level of the prefiltered pyramid (issue 13).
#ifndef SPMM_LEVELS
#define SPMM_LEVELS 1
#endif
#ifndef SPMM_FILTER
#define SPMM_FILTER 0
#endif
#ifndef SPMM_PARALLAX
#define SPMM_PARALLAX 0
#endif
#ifndef SPMM_SHADOWING
#define SPMM_SHADOWING 0
#endif
uniform highp usampler2D spmmTexels; // r: cluster id, g: lobe count
uniform highp usampler2DArray spmmLobes; // layer j: rgb lobe j's weight as half bits, a: index
uniform highp sampler2D spmmLobeTable; // 2 texels a lobe: (family, p0..p2), (normal, twist)
// Live edits: an RGB tint, a roughness scale on the lobes, a residual strength.
uniform vec3 spmmTint;
uniform float spmmRoughnessScale;
uniform float spmmResidualStrength;
#if SPMM_RESIDUAL_MODE > 0
uniform highp sampler2DArray spmmResidual; // level l's layer r_l + c*(1+K_l)+k: mean, basis k
#endif
// Per level (SPMM_LEVELS compiled in: src/material/spmmDefines.js): its rectangle in the atlases
// (x, y, width, height), and (r_l, K_l): the residual layer of its cluster 0 and its LPCA
// components (docs/format.md, manifest field levels).
uniform ivec4 spmmLevelRect[SPMM_LEVELS];
uniform ivec2 spmmLevelResidual[SPMM_LEVELS];
// Stochastic filtering (texel_select.glsl): this frame's sample index, shared by every material,
// and a bias added to the level of detail (levels; 0 in the viewer, for benchmarks to tune).
uniform uint spmmSample;
uniform float spmmLodBias;
#if SPMM_LPCA > 0
uniform highp sampler2DArray spmmLpca; // layer k/4, channel k%4: LPCA coefficient k
#endif
// One direction table per set (src/material/directionTables.js, read by direction_weights.glsl).
uniform sampler2D spmmLightTable;
uniform sampler2D spmmViewTable;
uniform ivec4 spmmLightSections;
uniform ivec4 spmmViewSections;
uniform ivec3 spmmLightShape;
uniform ivec3 spmmViewShape;
// Relief (issue 14; manifest field relief, src/material/spmmDefines.js): the height field (level
// 0, heights in level-0 texel widths; shaders/parallax.glsl), its largest height, the march's
// steps (the knob parallaxSteps) and refinements; the horizon map (level 0, two layers: the
// horizon angles of sectors 0-3 and 4-7; shaders/horizon_visibility.glsl) and the visibility's
// softness (radians). Compiled only for the materials that use them.
#if SPMM_PARALLAX
uniform highp sampler2D spmmHeight;
uniform float spmmHeightMax;
uniform int spmmParallaxSteps;
uniform int spmmParallaxRefinements;
#endif
#if SPMM_PARALLAX == 2
// Relief method reprojection: view direction i's (x, y) at texel (i % 256, i / 256), RG32F
// (src/material/viewPoints.js; z = sqrt(max(0, 1 - x^2 - y^2))).
uniform highp sampler2D spmmViewPoints;
#endif
#if SPMM_SHADOWING
uniform highp sampler2DArray spmmHorizon;
uniform float spmmHorizonSoftness;
#endif
