#version 460
// scan4_p1.comp: instantiation of scan.glsl (scan_nodes, pass 1).
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#define SCAN_PASS 1
#include "scan.glsl"
