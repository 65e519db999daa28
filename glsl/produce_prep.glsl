// produce_prep.glsl: the valid triangles' scan with the preparation fused in (`Tuning::prep_scan`,
// the scan2_p1_prep variant of scan.glsl, SCAN_IN_BLOCK): each element is triangle i's valid flag,
// from prep_triangle (build_prep.glsl), so the preparation and the scan take one dispatch and the
// compaction reads prefixes within blocks plus their block's offset (BUILD_FLAG_PREP_SCAN).
#include "build_prep.glsl"
void produce_init() { prep_init(); }
uvec4 produce(uint i) { return uvec4(prep_triangle(i) ? 1u : 0u, 0u, 0u, 0u); }
void produce_finish() { prep_finish(); }
