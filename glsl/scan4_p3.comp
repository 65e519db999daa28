#version 460
// scan4_p3.comp: instantiation of scan.glsl (scan_nodes, pass 3).
#define SCAN_WIDTH 4
#define SCAN_DATA scan_nodes
#define SCAN_PASS 3
#include "scan.glsl"
