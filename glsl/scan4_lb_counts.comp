#version 460
// scan4_lb_counts.comp: the whole node scan in one pass (scan_lb.glsl) with the node counts fused
// in (produce_counts.glsl).
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#include "scan_lb.glsl"
#include "produce_counts.glsl"
