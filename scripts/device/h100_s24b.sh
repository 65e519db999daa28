#!/bin/bash
# Twenty-third session, second run (about 2 minutes): h100_s24.sh with `kdtree-vk.45` (the batched
# big-subtree kernel with its bookkeeping a thread a node), without the knobs.
A=./kdtree-vk.45 KNOBS=0 exec bash .carry/h100_s24.sh
