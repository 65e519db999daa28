#version 460
// scan2_lb_classify.comp: the whole reference scan in one pass (scan_lb.glsl) with the
// classification fused in (produce_classify.glsl).
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#include "scan_lb.glsl"
#include "produce_classify.glsl"
