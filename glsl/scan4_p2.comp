#version 460
// scan4_p2.comp: instantiation of scan.glsl (scan_nodes, pass 2).
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#define SCAN_PASS 2
#include "scan.glsl"
