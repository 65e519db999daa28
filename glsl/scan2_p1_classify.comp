#version 460
// scan2_p1_classify.comp: pass 1 of the reference scan fused with the classification
// (produce_classify.glsl): stored as the scan's input and reduced into the block sums.
#define SCAN_WIDTH 2
#define SCAN_DATA scan_refs
#define SCAN_PASS 1
#define SCAN_PRODUCE
#include "scan.glsl"
#include "produce_classify.glsl"
