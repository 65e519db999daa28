//! Compiles the GLSL to SPIR-V with shaderc, ahead of time, and writes the constants Rust and GLSL
//! share.
//!
//! * Every `glsl/*.comp` with a body of its own (and the ray-tracing stages `*.rgen`, `*.rmiss`,
//!   `*.rchit`, and the examples' `*.comp`) compiles as it is.
//! * Kernels that are one source compiled several ways come from `VARIANTS`: a name, the sources
//!   it includes in order, and the macro definitions that select the variant. `TEST_VARIANTS`
//!   (test-only branches and the CPU twin's 32 bins) compile only with the `test-hooks` feature,
//!   so the shipped SPIR-V holds no test code.
//! * Every kernel that includes build_common.glsl also compiles as `<name>_bda` with `BUILD_BDA`
//!   defined: its arrays through buffer device addresses, for scenes beyond maxStorageBufferRange.
//! * `SHARED` is the one definition of every constant both sides use: build.rs writes it as
//!   `$OUT_DIR/shared_constants.glsl` (`#define`s, included by common.glsl) and
//!   `$OUT_DIR/shared_constants.rs` (`pub const`s, included by src/gpu_types.rs).
//!
//! `#include "x.glsl"` resolves from `glsl/` (then `$OUT_DIR`); each file read gets a
//! `cargo:rerun-if-changed`. A compile error fails the build with shaderc's message, which names the
//! file and line. The SPIR-V lands in `$OUT_DIR/<name>.spv` and is embedded with `include_bytes!`.
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

/// (name, value, meaning): u32 constants shared by Rust and GLSL.
const SHARED: &[(&str, u32, &str)] = &[
    ("KD_LEAF", 3, "`KdNode::b & 3` of a leaf (0..2: the split axis of an interior node)"),
    ("KD_MISS", 0xFFFF_FFFF, "`Hit::prim` of a ray that hit nothing (t = -1)"),
    ("KD_FAULT", 0xFFFF_FFFE, "`Hit::prim` when traversal gave up: corrupt tree or stack overflow"),
    ("KD_SKIPPED", 0xFFFF_FFFD, "`Hit::prim` of an inactive ray (tmax < tmin): not traced"),
    ("KD_STACK_SIZE", 64, "entries of the traversal stack"),
    ("TRACE_MODE_CAMERA", 0, "trace.comp: rays generated from the camera in push constants"),
    ("TRACE_MODE_BUFFER", 1, "trace.comp: rays read from the ray buffer"),
    ("TRACE_FLAG_ANY_HIT", 1, "stop at the first hit (shadow rays)"),
    ("TRACE_FLAG_CULL_BACK", 2, "skip triangles seen from behind (clockwise from the ray origin, in object space)"),
    ("TLAS_LEAF", 0x8000_0000, "top-level child reference: an instance (low bits) rather than a node"),
    ("TLAS_NONE", 0xFFFF_FFFF, "top level: no node (the root of an empty scene, the root's parent)"),
    ("TLAS_SORT_BLOCK", 512, "keys a workgroup of the top level's bitonic sort holds in shared memory"),
    ("SHADE_FLAG_ALL_HITS", 1, "ablation: a shadow ray for every primary hit, light behind it or not"),
    ("SHADE_FLAG_COLORS", 4, "composite_instances: each triangle's base colour from the colour buffer"),
    ("SHADE_FLAG_DIFFUSE", 2, "shade.comp: one cosine-distributed bounce ray per primary hit instead of a shadow ray"),
    ("SENTINEL", 0xDEAD_BEEF, "written into every output before a pass: an element still holding it was not written"),
    ("BUILD_TWIN_BINS", 32, "bins per axis of the CPU twin of the bin and split passes (tests)"),
    ("BUILD_SMALL", 1024, "nodes of at most this many references take the exact in-workgroup sweep"),
    (
        "BUILD_BIN_INLINE_MAX",
        65_536,
        "largest bin_inline_max: large nodes of at most bin_inline_max references are binned by their split workgroup",
    ),
    (
        "BUILD_MID_MAX",
        256,
        "largest mid_refs: nodes of more than tiny_refs and at most mid_refs references take build_split_mid",
    ),
    (
        "BUILD_DIRECT_LEVELS_MAX",
        16_777_216,
        "largest direct_levels_max: builds of at most this many references a level may dispatch their levels directly",
    ),
    ("BUILD_TINY_MAX", 32, "largest tiny_refs: nodes of at most tiny_refs references take the sweep in one thread"),
    ("BUILD_SUBTREE_MAX", 64, "nodes of at most this many references get their whole subtree built by one workgroup"),
    (
        "BUILD_SUBTREE_BIG_MAX",
        256,
        "with BUILD_FLAG_SUBTREE_BIG: nodes of at most this many references (build_subtree_big beyond 64)",
    ),
    ("BUILD_SCAN_BLOCK", 1024, "elements of one block of a scan (256 threads, 4 elements each)"),
    ("BUILD_SCAN_SHORT_MAX", 262_144, "scans of at most this many elements (256 blocks) run without their pass 2"),
    ("BUILD_FLAG_NO_EMPTY_CUT", 1, "ablation: no empty-space cut candidates"),
    ("BUILD_FLAG_NO_TERMINATION", 2, "ablation: no leaf for lack of a split that pays (depth cap only)"),
    ("BUILD_FLAG_NO_ZERO_SKIP", 4, "ablation: the bin pass runs over every level's references"),
    ("BUILD_FLAG_NO_SUBTREE", 8, "small nodes stay in the level-by-level build to the end"),
    ("BUILD_FLAG_TEST_STALL", 16, "test-hooks: look-back waits look for a ticket no tile has (the stall path)"),
    (
        "BUILD_FLAG_SCAN_FUSED",
        32,
        "scan pass 1: its last workgroup scans the block sums (pass 2 fused in: no dispatch of its own)",
    ),
    ("BUILD_FLAG_TEST_REBUILD", 64, "test-hooks: the subtree pass keeps only every other subtree"),
    ("BUILD_FLAG_SUBTREE_DEEP", 128, "the subtree pass builds a node at a time, depth-first (not a level at a time)"),
    (
        "BUILD_FLAG_TEST_NARROW",
        256,
        "test-hooks: the subtree pass's frontier holds 2 nodes for every other subtree (its deep fallback)",
    ),
    (
        "BUILD_FLAG_REFS_ONE_PASS",
        512,
        "the level's reference scan in one dispatch: prefixes within blocks, readers add the block's offset",
    ),
    ("BUILD_FLAG_TEST_CUT", 2048, "test-hooks: the subtree kernels flag every subtree as cut short"),
    (
        "BUILD_FLAG_RESUME",
        4096,
        "build_level_init continues a paused build: the next level's dispatches from the state",
    ),
    (
        "BUILD_FLAG_SUBTREE_BIG",
        1024,
        "the subtree pass takes nodes of up to BUILD_SUBTREE_BIG_MAX references (Tuning::subtree_big)",
    ),
    (
        "BUILD_FLAG_EARLY_ROOTS",
        8192,
        "a ranked level's emit puts its children that are subtree roots on the subtree list (Tuning::early_roots)",
    ),
    (
        "BUILD_FLAG_DIRECT_LEVELS",
        16384,
        "the level passes are dispatched directly (Tuning::direct_levels_max): kernels leave idle workgroups at once",
    ),
    (
        "BUILD_FLAG_PREP_SCAN",
        65536,
        "the valid triangles' scan with the preparation fused in (scan2_p1_prep): prefixes within blocks",
    ),
    (
        "BUILD_RANKED_NODES_MAX",
        512,
        "most nodes a ranked level (Tuning::split_ranks) may have: each emit/scatter workgroup scans them all",
    ),
    (
        "BUILD_SUBTREE_FOLD_MAX",
        4096,
        "subtree lists of at most this many roots: the counting pass scans their counts (Tuning::subtree_fold)",
    ),
    ("BUILD_OVF_REFS", 1, "BuildState::overflow: the reference capacity"),
    ("BUILD_OVF_LEVEL_NODES", 2, "BuildState::overflow: the level-node capacity"),
    ("BUILD_OVF_NODES", 4, "BuildState::overflow: the tree-node capacity"),
    ("BUILD_OVF_LEAF_REFS", 8, "BuildState::overflow: the leaf-reference capacity"),
    ("BUILD_OVF_BAD_INDEX", 16, "BuildState::overflow: bad input, an index out of range"),
    ("BUILD_OVF_BAD_VERTEX", 32, "BuildState::overflow: bad input, a non-finite vertex coordinate"),
    ("BUILD_OVF_SUBTREES", 64, "BuildState::overflow: the subtree-root capacity"),
    ("BUILD_OVF_SCAN_STALL", 128, "BuildState::overflow: a look-back scan waited too long (re-run with 3-pass scans)"),
    (
        "BUILD_OVF_LEVELS",
        256,
        "BuildState::overflow: the build paused before a level it did not record, or recorded without its bin pass",
    ),
    (
        "BUILD_OVF_SUBTREE_CUT",
        512,
        "BuildState::overflow: a subtree kernel's loops were cut short (lavapipe's loop limit; re-run without it)",
    ),
    (
        "BUILD_OVF_BOUNDS",
        1024,
        "BuildState::overflow: a directly dispatched level outgrew the bounds fitted to the last tree (re-run without)",
    ),
    ("BUILD_NONE", 0xFFFF_FFFF, "no index (bin slot of a small node, ...)"),
    ("BUILD_BIN_INLINE", 0xFFFF_FFFE, "bin slot of a large node its split workgroup bins (BuildPush::bin_inline_max)"),
    ("BUILD_AXIS_LEAF", 3, "BuildNode::axis of a leaf"),
    ("BUILD_AXIS_SUBTREE", 4, "BuildNode::axis of a subtree root: a leaf for the levels, split by build_subtree"),
];

/// A kernel compiled from shared sources: output name, sources in order, macro definitions.
struct Variant(&'static str, &'static [&'static str], &'static [(&'static str, &'static str)]);

const SCAN2: (&str, &str) = ("SCAN_WIDTH", "2");
const SCAN4: (&str, &str) = ("SCAN_WIDTH", "4");
const REFS: (&str, &str) = ("SCAN_DATA", "scan_refs");
const NODES: (&str, &str) = ("SCAN_DATA", "scan_nodes");
const PRODUCE: (&str, &str) = ("SCAN_PRODUCE", "");
const SHORT: (&str, &str) = ("SCAN_SHORT", "");
const WRITE: (&str, &str) = ("SUBTREE_WRITE", "");
const FOLD: (&str, &str) = ("SUBTREE_FOLD", "");
const CLOCK: (&str, &str) = ("SUBTREE_CLOCK", "");
const TEST: (&str, &str) = ("KD_TEST_HOOKS", "");
const LEAF: (&str, &str) = ("KD_LEAF_TRIS", "");
const SORT_SHARED: (&str, &str) = ("SPLIT_SORT_SHARED", "");
const BUCKET: (&str, &str) = ("SPLIT_BUCKET", "");
const RANKS: (&str, &str) = ("SPLIT_RANKS", "");

const VARIANTS: &[Variant] = &[
    // bins per axis of large nodes: the Fast, Balanced and High presets
    Variant("build_bin_b16", &["build_bin.glsl"], &[("BUILD_BINS", "16")]),
    Variant("build_bin_b64", &["build_bin.glsl"], &[("BUILD_BINS", "64")]),
    Variant("build_bin_b128", &["build_bin.glsl"], &[("BUILD_BINS", "128")]),
    Variant("build_split_b16", &["build_split.glsl"], &[("BUILD_BINS", "16")]),
    Variant("build_split_b64", &["build_split.glsl"], &[("BUILD_BINS", "64")]),
    Variant("build_split_b128", &["build_split.glsl"], &[("BUILD_BINS", "128")]),
    // nodes of tiny_refs + 1 to mid_refs references (no binning: the bin count does not matter)
    Variant("build_split_mid", &["build_split.glsl"], &[("SPLIT_MID", "")]),
    // the same with the sort's every stride through shared memory (`Tuning::register_sort` off;
    // also its fallback where a workgroup is no whole number of subgroups)
    Variant("build_split_b16_shared", &["build_split.glsl"], &[("BUILD_BINS", "16"), SORT_SHARED]),
    Variant("build_split_b64_shared", &["build_split.glsl"], &[("BUILD_BINS", "64"), SORT_SHARED]),
    Variant("build_split_b128_shared", &["build_split.glsl"], &[("BUILD_BINS", "128"), SORT_SHARED]),
    Variant("build_split_mid_shared", &["build_split.glsl"], &[("SPLIT_MID", ""), SORT_SHARED]),
    Variant("build_split_mid_count", &["build_split.glsl"], &[("SPLIT_MID", ""), ("SPLIT_COUNT", "")]),
    // the bucketed sweep: the sorted sweep's counts without the sort (`Tuning::bucket_sweep`)
    Variant("build_split_b16_bucket", &["build_split.glsl"], &[("BUILD_BINS", "16"), BUCKET]),
    Variant("build_split_b64_bucket", &["build_split.glsl"], &[("BUILD_BINS", "64"), BUCKET]),
    Variant("build_split_b128_bucket", &["build_split.glsl"], &[("BUILD_BINS", "128"), BUCKET]),
    Variant("build_split_mid_bucket", &["build_split.glsl"], &[("SPLIT_MID", ""), BUCKET]),
    // the split kernels of ranked levels (Tuning::split_ranks): the bucketed sweep's, and the
    // tiny kernel, also ranking their nodes' references
    Variant("build_split_b16_bucket_ranked", &["build_split.glsl"], &[("BUILD_BINS", "16"), BUCKET, RANKS]),
    Variant("build_split_b64_bucket_ranked", &["build_split.glsl"], &[("BUILD_BINS", "64"), BUCKET, RANKS]),
    Variant("build_split_b128_bucket_ranked", &["build_split.glsl"], &[("BUILD_BINS", "128"), BUCKET, RANKS]),
    Variant("build_split_mid_bucket_ranked", &["build_split.glsl"], &[("SPLIT_MID", ""), BUCKET, RANKS]),
    Variant("build_split_tiny", &["build_split_tiny.glsl"], &[]),
    Variant("build_split_tiny_ranked", &["build_split_tiny.glsl"], &[RANKS]),
    // a level's end: emit and scatter; for ranked levels (Tuning::split_ranks) with its own
    // scan of the level's nodes
    Variant("build_emit_scatter", &["build_emit_scatter.glsl"], &[]),
    Variant("build_emit_scatter_ranked", &["build_emit_scatter.glsl"], &[("EMIT_RANKED", "")]),
    // the subtree pass: count (and keep), then copy (or build again what was not kept)
    Variant("build_subtree_count", &["build_subtree.glsl"], &[]),
    Variant("build_subtree_copy", &["build_subtree.glsl"], &[WRITE]),
    // the counting pass that also scans the roots' counts and places the subtrees (Tuning::subtree_fold)
    Variant("build_subtree_count_fold", &["build_subtree.glsl"], &[FOLD]),
    // the same stamping its stages with the SM's cycle counter (Tuning::subtree_clock, a measurement)
    Variant("build_subtree_count_fold_clock", &["build_subtree.glsl"], &[FOLD, CLOCK]),
    // its roots of BUILD_SUBTREE_MAX + 1 to BUILD_SUBTREE_BIG_MAX references (Tuning::subtree_big)
    Variant("build_subtree_big_count", &["build_subtree_big.glsl"], &[]),
    Variant("build_subtree_big_copy", &["build_subtree_big.glsl"], &[WRITE]),
    // 3-pass scans: pass 1 (with what it scans produced in place), 2, 3
    Variant("scan2_p1", &["scan.glsl"], &[SCAN2, REFS, ("SCAN_PASS", "1")]),
    Variant("scan2_p2", &["scan.glsl"], &[SCAN2, REFS, ("SCAN_PASS", "2")]),
    Variant("scan2_p3", &["scan.glsl"], &[SCAN2, REFS, ("SCAN_PASS", "3")]),
    Variant("scan4_p1", &["scan.glsl"], &[SCAN4, NODES, ("SCAN_PASS", "1")]),
    Variant("scan4_p2", &["scan.glsl"], &[SCAN4, NODES, ("SCAN_PASS", "2")]),
    Variant("scan4_p3", &["scan.glsl"], &[SCAN4, NODES, ("SCAN_PASS", "3")]),
    // pass 3 without pass 2, for scans of at most BUILD_SCAN_SHORT_MAX elements
    Variant("scan2_p3_short", &["scan.glsl"], &[SCAN2, REFS, ("SCAN_PASS", "3"), SHORT]),
    Variant("scan4_p3_short", &["scan.glsl"], &[SCAN4, NODES, ("SCAN_PASS", "3"), SHORT]),
    Variant("scan2_p1_classify", &["scan.glsl", "produce_classify.glsl"], &[SCAN2, REFS, ("SCAN_PASS", "1"), PRODUCE]),
    // the valid triangles' scan with the preparation fused in, prefixes within blocks
    // (`Tuning::prep_scan`: one dispatch for build_prep and the scan's passes)
    Variant(
        "scan2_p1_prep",
        &["scan.glsl", "produce_prep.glsl"],
        &[
            SCAN2,
            REFS,
            ("SCAN_PASS", "1"),
            PRODUCE,
            ("SCAN_PRODUCE_INIT", ""),
            ("SCAN_PRODUCE_FINISH", ""),
            ("SCAN_IN_BLOCK", ""),
        ],
    ),
    // the same storing prefixes within blocks (`Tuning::one_pass_refs`: no pass 3)
    Variant(
        "scan2_p1_classify_in_block",
        &["scan.glsl", "produce_classify.glsl"],
        &[SCAN2, REFS, ("SCAN_PASS", "1"), PRODUCE, ("SCAN_IN_BLOCK", "")],
    ),
    Variant("scan4_p1_counts", &["scan.glsl", "produce_counts.glsl"], &[SCAN4, NODES, ("SCAN_PASS", "1"), PRODUCE]),
    // the treelet pass's scan, each top pair's cluster size produced in place (build_treelet.glsl)
    Variant(
        "scan2_p1_treelet",
        &["scan.glsl", "produce_treelet.glsl"],
        &[SCAN2, REFS, ("SCAN_PASS", "1"), PRODUCE, ("SCAN_PRODUCE_INIT", "")],
    ),
    // the node scan (with the node counts) in one dispatch by decoupled look-back
    Variant("scan4_lb_counts", &["scan_lb.glsl", "produce_counts.glsl"], &[SCAN4, NODES]),
    // the benchmark's ray-cast ablations and profile (trace.glsl says what each leaves out)
    // the trace kernel over leaf-ordered triangles (what ships where a tree has them)
    Variant("trace_leaf", &["trace.glsl"], &[LEAF]),
    Variant("trace_norefine", &["trace.glsl"], &[LEAF, ("KD_NO_REFINE", "")]),
    Variant("trace_hwdiv", &["trace.glsl"], &[LEAF, ("KD_HW_DIV", "")]),
    Variant("trace_ifif", &["trace.glsl"], &[LEAF, ("KD_IF_IF", "")]),
    Variant("trace_stacked", &["trace.glsl"], &[LEAF, ("KD_STACK_RECORD", "")]),
    // the f64-free kernel by name, for `trace=ff` where the device ships the f64 one
    Variant("trace_ff", &["trace.glsl"], &[LEAF]),
    // the f64-free kernel at 128 and 256 threads a workgroup (against trace_ff's 64)
    Variant("trace_wg128", &["trace.glsl"], &[LEAF, ("KD_TRACE_WG", "128")]),
    Variant("trace_wg256", &["trace.glsl"], &[LEAF, ("KD_TRACE_WG", "256")]),
    // (needs shaderFloat64: made only on a device created with it, `f64_wanted`)
    Variant("trace_f64", &["trace.glsl"], &[LEAF, ("KD_F64", "")]),
    // the leaf loop loading the next triangle before testing this one, f64-free and f64
    Variant("trace_prefetch", &["trace.glsl"], &[LEAF, ("KD_LEAF_PREFETCH", "")]),
    Variant("trace_f64_prefetch", &["trace.glsl"], &[LEAF, ("KD_F64", ""), ("KD_LEAF_PREFETCH", "")]),
    // a node's record with its children's (wide_nodes.comp), f64-free and f64, and its profile
    Variant("trace_wide", &["trace.glsl"], &[LEAF, ("KD_WIDE", "")]),
    Variant("trace_f64_wide", &["trace.glsl"], &[LEAF, ("KD_F64", ""), ("KD_WIDE", "")]),
    Variant("trace_wide_count", &["trace.glsl"], &[LEAF, ("KD_WIDE", ""), ("KD_COUNT", "")]),
    // each leaf's box of its triangles (leaf_boxes.comp), f64-free and f64, and its profile
    Variant("trace_boxes", &["trace.glsl"], &[LEAF, ("KD_LEAF_BOXES", "")]),
    Variant("trace_f64_boxes", &["trace.glsl"], &[LEAF, ("KD_F64", ""), ("KD_LEAF_BOXES", "")]),
    Variant("trace_boxes_count", &["trace.glsl"], &[LEAF, ("KD_LEAF_BOXES", ""), ("KD_COUNT", "")]),
    Variant("trace_count", &["trace.glsl"], &[("KD_COUNT", "")]),
    Variant("trace_leaf_count", &["trace.glsl"], &[LEAF, ("KD_COUNT", "")]),
    // the shadow-ray setup and the pixel colours of a two-level scene
    Variant("shade_instances", &["shade.glsl"], &[("KD_INSTANCED", "")]),
    Variant("composite_instances", &["composite.glsl"], &[("KD_INSTANCED", "")]),
    // the top level of a two-level scene, a pass each (tlas.glsl says what each does)
    Variant("tlas_prep", &["tlas.glsl"], &[("TLAS_PASS", "1")]),
    Variant("tlas_morton", &["tlas.glsl"], &[("TLAS_PASS", "2")]),
    Variant("tlas_sort_local", &["tlas.glsl"], &[("TLAS_PASS", "3")]),
    Variant("tlas_sort_step", &["tlas.glsl"], &[("TLAS_PASS", "4")]),
    Variant("tlas_hierarchy", &["tlas.glsl"], &[("TLAS_PASS", "5")]),
    Variant("tlas_leaves", &["tlas.glsl"], &[("TLAS_PASS", "6")]),
    Variant("tlas_segments", &["tlas.glsl"], &[("TLAS_PASS", "7")]),
    Variant("tlas_nodes", &["tlas.glsl"], &[("TLAS_PASS", "8")]),
];

/// Only with the `test-hooks` feature: the test flags' branches, and the CPU twin's bin count.
const TEST_VARIANTS: &[Variant] = &[
    Variant("build_bin_b32", &["build_bin.glsl"], &[("BUILD_BINS", "32")]),
    Variant("build_split_b32", &["build_split.glsl"], &[("BUILD_BINS", "32")]),
    Variant("build_split_b32_shared", &["build_split.glsl"], &[("BUILD_BINS", "32"), SORT_SHARED]),
    Variant("build_split_b32_bucket", &["build_split.glsl"], &[("BUILD_BINS", "32"), BUCKET]),
    Variant("build_split_b32_bucket_ranked", &["build_split.glsl"], &[("BUILD_BINS", "32"), BUCKET, RANKS]),
    Variant("build_subtree_count_test", &["build_subtree.glsl"], &[TEST]),
    Variant("build_subtree_copy_test", &["build_subtree.glsl"], &[WRITE, TEST]),
    Variant("build_subtree_count_fold_test", &["build_subtree.glsl"], &[FOLD, TEST]),
    Variant("build_subtree_big_count_test", &["build_subtree_big.glsl"], &[TEST]),
    Variant("build_subtree_big_copy_test", &["build_subtree_big.glsl"], &[WRITE, TEST]),
    Variant("scan4_lb_counts_test", &["scan_lb.glsl", "produce_counts.glsl"], &[SCAN4, NODES, TEST]),
    Variant("exact_probe", &["exact_probe.glsl"], &[]),
    // kd_div_rn with its fast path's estimate pushed up to 4 ulps off, so its corrections run even
    // where the hardware divides exactly (lavapipe)
    Variant("exact_probe_skew", &["exact_probe.glsl"], &[("KD_DIV_TEST_SKEW", "1")]),
];

fn main() -> Result<()> {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    let glsl = root.join("glsl");
    let out = PathBuf::from(std::env::var("OUT_DIR")?);
    println!("cargo:rerun-if-changed={}", glsl.display());
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    // which shaderc the shaderc crate linked (it takes SHADERC_LIB_DIR when the merged archive is
    // there, else it built from source): one line in the build's output
    match std::env::var_os("SHADERC_LIB_DIR").map(PathBuf::from) {
        Some(d) if d.join("libshaderc_combined.a").exists() => {
            println!("cargo:warning=shaderc: the system library merged in {}", d.display())
        }
        _ => println!("cargo:warning=shaderc: built from source (scripts/setup.sh makes the faster system library)"),
    }
    write_constants(&out)?;

    let compiler = shaderc::Compiler::new().ok_or_else(|| anyhow!("shaderc: no compiler"))?;
    let examples = root.join("examples");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&glsl)
        .with_context(|| format!("reading {}", glsl.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    // the examples' own shaders (an engine's, including the shipped GLSL from glsl/)
    if let Ok(rd) = std::fs::read_dir(&examples) {
        println!("cargo:rerun-if-changed={}", examples.display());
        entries
            .extend(rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == "comp")));
    }
    entries.sort();
    let stages = ["comp", "rgen", "rmiss", "rchit"];
    let mut failures = Vec::new();
    let mut modules: Vec<String> = Vec::new();
    for path in entries.iter().filter(|p| p.extension().is_some_and(|e| stages.contains(&e.to_str().unwrap_or("")))) {
        println!("cargo:rerun-if-changed={}", path.display());
        let src = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let ext = path.extension().unwrap().to_string_lossy().to_string();
        let stem = path.file_stem().unwrap().to_string_lossy();
        let file = if ext == "comp" { format!("{stem}.spv") } else { format!("{stem}_{ext}.spv") };
        if let Err(e) = compile(&compiler, &glsl, &out, &src, &path.display().to_string(), &ext, &file) {
            failures.push(format!("{e:#}"));
        }
        modules.push(file);
        if uses_build_common(&glsl, &src) {
            // the buffer-device-address variant: `#define BUILD_BDA` after the #version line
            let (version, rest) = src.split_once('\n').unwrap_or((&src, ""));
            let bda = format!("{version}\n#define BUILD_BDA 1\n{rest}");
            let name = format!("{stem}_bda.spv");
            if let Err(e) =
                compile(&compiler, &glsl, &out, &bda, &format!("{} (BUILD_BDA)", path.display()), &ext, &name)
            {
                failures.push(format!("{e:#}"));
            }
            modules.push(name);
        }
    }
    let test_hooks = std::env::var_os("CARGO_FEATURE_TEST_HOOKS").is_some();
    let variants = VARIANTS.iter().chain(TEST_VARIANTS.iter().filter(|_| test_hooks));
    for Variant(name, sources, defines) in variants {
        let mut body = String::new();
        for (k, v) in *defines {
            body += &format!("#define {k} {v}\n");
        }
        for s in *sources {
            body += &format!("#include \"{s}\"\n");
        }
        let bda = uses_build_common(&glsl, &body);
        for (suffix, extra) in [("", ""), ("_bda", "#define BUILD_BDA 1\n")].into_iter().take(1 + bda as usize) {
            let src = format!("#version 460\n{extra}{body}");
            if let Err(e) = compile(
                &compiler,
                &glsl,
                &out,
                &src,
                &format!("{name}{suffix} (variant of {})", sources.join(" + ")),
                "comp",
                &format!("{name}{suffix}.spv"),
            ) {
                failures.push(format!("{e:#}"));
            }
            modules.push(format!("{name}{suffix}.spv"));
        }
    }
    if !failures.is_empty() {
        return Err(anyhow!("shader compilation failed:\n{}", failures.join("\n")));
    }
    // every module compiled, for the test that no module declares a capability the crate does not
    // ask the device for (src/vk/spirv.rs)
    let list: String = modules
        .iter()
        .map(|f| format!("    (\"{f}\", include_bytes!(concat!(env!(\"OUT_DIR\"), \"/{f}\"))),\n"))
        .collect();
    let head = "// Generated by build.rs: every SPIR-V module it compiled.\npub const MODULES: &[(&str, &[u8])] = &[";
    std::fs::write(out.join("spirv_modules.rs"), format!("{head}\n{list}];\n"))?;
    Ok(())
}

/// Whether `src` includes build_common.glsl, directly or through other files of `dir`: such a
/// kernel also gets a `_bda` variant (its arrays through buffer device addresses).
fn uses_build_common(dir: &Path, src: &str) -> bool {
    src.lines().filter_map(|l| l.trim().strip_prefix("#include \"")?.strip_suffix('"')).any(|inc| {
        inc == "build_common.glsl" || std::fs::read_to_string(dir.join(inc)).is_ok_and(|s| uses_build_common(dir, &s))
    })
}

/// `SHARED` as GLSL `#define`s and Rust `pub const`s.
fn write_constants(out: &Path) -> Result<()> {
    let mut glsl = String::from("// Generated by build.rs from its SHARED table: do not edit.\n");
    let mut rs = String::from("// Generated by build.rs from its SHARED table: do not edit.\n");
    for (name, value, doc) in SHARED {
        glsl += &format!("#define {name} {value:#X}u  // {doc}\n");
        rs += &format!("/// {doc}\npub const {name}: u32 = {value:#X};\n");
    }
    std::fs::write(out.join("shared_constants.glsl"), glsl)?;
    std::fs::write(out.join("shared_constants.rs"), rs)?;
    Ok(())
}

fn compile(
    compiler: &shaderc::Compiler,
    dir: &Path,
    out: &Path,
    src: &str,
    what: &str,
    ext: &str,
    file: &str,
) -> Result<()> {
    let mut opts = shaderc::CompileOptions::new().ok_or_else(|| anyhow!("shaderc: no options"))?;
    opts.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
    opts.set_target_spirv(shaderc::SpirvVersion::V1_5);
    opts.set_optimization_level(shaderc::OptimizationLevel::Performance);
    opts.set_generate_debug_info();
    let (dir, gen) = (dir.to_path_buf(), out.to_path_buf());
    opts.set_include_callback(move |name, _ty, _from, _depth| {
        let p = if dir.join(name).exists() { dir.join(name) } else { gen.join(name) };
        println!("cargo:rerun-if-changed={}", p.display());
        std::fs::read_to_string(&p)
            .map(|content| shaderc::ResolvedInclude { resolved_name: p.display().to_string(), content })
            .map_err(|e| format!("cannot include {}: {e}", p.display()))
    });
    let kind = match ext {
        "rgen" => shaderc::ShaderKind::RayGeneration,
        "rmiss" => shaderc::ShaderKind::Miss,
        "rchit" => shaderc::ShaderKind::ClosestHit,
        _ => shaderc::ShaderKind::Compute,
    };
    let art = compiler.compile_into_spirv(src, kind, what, "main", Some(&opts)).map_err(|e| anyhow!("{e}"))?;
    if art.get_num_warnings() > 0 {
        println!("cargo:warning={}: {}", what, art.get_warning_messages().replace('\n', " | "));
    }
    std::fs::write(out.join(file), art.as_binary_u8())?;
    Ok(())
}
