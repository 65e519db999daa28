#version 460
// scan4_p1_counts.comp: pass 1 of the node scan fused with the node counts (produce_counts.glsl):
// stored as the scan's input and reduced into the block sums.
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#define SCAN_PASS 1
#define SCAN_PRODUCE
#include "scan.glsl"
#include "produce_counts.glsl"
