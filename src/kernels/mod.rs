//! GPU passes. Each pass is a `Kernel` built from SPIR-V that build.rs compiled ahead of time; the
//! functions here only *record* into a command buffer they are given (binding, push constants,
//! dispatches) and say which barrier they expect before and leave after.
pub mod build;
pub mod build_twin;
pub mod tlas;
pub mod trace;

use crate::animate::DeformPush;
use crate::gpu_types::{ShadePush, TracePush};
use crate::vk::{check_table, find_spec, Context, Kernel, KernelSpec};
use crate::Result;

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv"))
    };
}

const TP: u32 = std::mem::size_of::<TracePush>() as u32;
const SP: u32 = std::mem::size_of::<ShadePush>() as u32;
const DP: u32 = std::mem::size_of::<DeformPush>() as u32;
const LP: u32 = std::mem::size_of::<crate::gpu_types::TlasPush>() as u32;

/// A table entry: name (the SPIR-V module's), bindings, push-constant bytes, local size.
macro_rules! spec {
    ($name:literal, $bindings:expr, $push:expr, $local:expr) => {
        KernelSpec {
            name: $name,
            spv: spirv!($name),
            bindings: $bindings,
            push: $push,
            sizes: &[$local],
            sized: false,
            bda: None,
        }
    };
}

/// What the ray-cast kernels (and `animate`'s deform pass) need; the builder's are in
/// `build::TABLE`. `Kernels::new` checks both tables against the device before making a pipeline.
pub const TABLE: &[KernelSpec] = &[
    spec!("trace", 6, TP, 64),
    spec!("shade", 6, SP, 64),
    spec!("composite", 8, SP, 64),
    spec!("layout_probe", 1, 0, 1),
    spec!("deform", 2, DP, 256),
    // the benchmark's clock warm-up and probe (bench::clock)
    spec!("clock_probe", 1, 4, 256),
    // the trace kernel over leaf-ordered triangles (binding 6), what ships where the tree has them
    spec!("trace_leaf", 7, TP, 64),
    // the benchmark's ray-cast ablations and profile (`trace::TraceVariant`, counts at the last
    // binding), made on first use
    spec!("trace_norefine", 7, TP, 64),
    spec!("trace_hwdiv", 7, TP, 64),
    spec!("trace_ifif", 7, TP, 64),
    spec!("trace_stacked", 7, TP, 64),
    spec!("trace_ff", 7, TP, 64),
    spec!("trace_wg128", 7, TP, 128),
    spec!("trace_wg256", 7, TP, 256),
    spec!("trace_f64", 7, TP, 64),
    spec!("trace_prefetch", 7, TP, 64),
    spec!("trace_f64_prefetch", 7, TP, 64),
    // a node's record with its children's at binding 7 (`trace=wide`), and what makes them
    spec!("trace_wide", 8, TP, 64),
    spec!("trace_f64_wide", 8, TP, 64),
    spec!("trace_wide_count", 9, TP, 64),
    spec!("wide_nodes", 5, 0, 256),
    spec!("trace_boxes", 8, TP, 64),
    spec!("trace_f64_boxes", 8, TP, 64),
    spec!("trace_boxes_count", 9, TP, 64),
    // the leaf references that cannot touch their cells dropped from copies of the tree and its
    // leaf triangles (`trace=culled`)
    spec!("leaf_parents", 5, 0, 256),
    spec!("leaf_cull", 3, 0, 256),
    spec!("trace_count", 7, TP, 64),
    spec!("trace_leaf_count", 8, TP, 64),
    // two-level scenes: the trace, and the top level's build passes (`tlas`)
    spec!("trace_instances", 10, TP, 64),
    spec!("shade_instances", 12, SP, 64),
    spec!("composite_instances", 13, SP, 64),
    spec!("tlas_prep", 7, LP, 64),
    spec!("tlas_morton", 7, LP, 64),
    spec!("tlas_sort_local", 7, LP, 256),
    spec!("tlas_sort_step", 7, LP, 64),
    spec!("tlas_hierarchy", 7, LP, 64),
    spec!("tlas_leaves", 7, LP, 64),
    spec!("tlas_segments", 7, LP, 64),
    spec!("tlas_nodes", 7, LP, 64),
];

/// The pipeline of `TABLE`'s entry `name`.
pub(crate) fn make(ctx: &Context, name: &str) -> Result<Kernel> {
    let s = find_spec(TABLE, name)?;
    s.make(ctx, s.sizes[0], false)
}

/// Every pipeline the crate uses, created once per context.
pub struct Kernels {
    /// Traces rays (closest or any hit), through refs -> indices -> vertices.
    pub trace: Kernel,
    /// The same over the leaf-ordered triangles: the f64-free kernel, or on a device where the f64
    /// one measurably pays (`Context::f64_trace`) the f64 one (`trace_f64`).
    pub trace_leaf: Kernel,
    /// The same testing each leaf's box before its triangles (`trace_boxes`, or `trace_f64_boxes`
    /// where `trace_leaf` is the f64 one): what ships where the tree has leaf boxes
    /// (`Tuning::leaf_boxes`).
    pub trace_leaf_boxes: Kernel,
    /// Spawns shadow rays from primary hits.
    pub shade: Kernel,
    /// Pixel colours from primary and shadow hits.
    pub composite: Kernel,
    /// Writes every shared struct for the layout test.
    pub layout_probe: Kernel,
    /// Two-level scenes: the trace and the top level's build passes.
    pub tlas: tlas::TlasKernels,
    build: build::BuildKernels,
    variants: [std::sync::OnceLock<Kernel>; LAZY_TRACE.len()],
}

/// The trace kernels made on first use (`Kernels::trace_named`): the benchmark's ablations and the
/// counting kernels, a slot each in `Kernels::variants`, and the passes the `trace=wide` and
/// `trace=culled` ablations need after a build (`trace::wide_nodes`, `trace::culled_leaves`; the
/// leaf boxes' pass is the build's). (The trace_f64 kernels need shaderFloat64.)
const LAZY_TRACE: [&str; 21] = [
    "trace_norefine",
    "trace_hwdiv",
    "trace_ifif",
    "trace_stacked",
    "trace_ff",
    "trace_wg128",
    "trace_wg256",
    "trace_count",
    "trace_leaf_count",
    "trace_f64",
    "trace_prefetch",
    "trace_f64_prefetch",
    "trace_wide",
    "trace_f64_wide",
    "trace_wide_count",
    "wide_nodes",
    "trace_boxes",
    "trace_f64_boxes",
    "trace_boxes_count",
    "leaf_parents",
    "leaf_cull",
];

impl Kernels {
    /// The GPU builder's pipelines.
    pub fn build(&self) -> &build::BuildKernels {
        &self.build
    }

    /// The compiler's statistics of the build kernels `plan` chooses (`kdtree-vk kernel-stats`:
    /// the `balanced` preset with `Tuning::for_device` unless `--config` says otherwise), each
    /// named `kernel@workgroup size`.
    pub fn build_statistics(
        &self,
        ctx: &Context,
        plan: &build::expert::Plan,
    ) -> Result<Vec<(String, crate::vk::Statistics)>> {
        self.build.statistics(ctx, plan)
    }

    /// Every trace kernel's compiler statistics (`Kernel::stats`; empty unless the device was
    /// opened with KDTREE_PIPELINE_STATS and reports them), the ablations' made for it.
    pub fn trace_statistics(&self, ctx: &Context) -> Result<Vec<(&'static str, crate::vk::Statistics)>> {
        ["trace", "trace_leaf"]
            .into_iter()
            .chain(
                LAZY_TRACE
                    .into_iter()
                    .filter(|&n| n.starts_with("trace") && (!n.starts_with("trace_f64") || ctx.float64_enabled())),
            )
            .map(|n| Ok((n, self.trace_named(ctx, n)?.stats.clone())))
            .collect()
    }

    /// A trace kernel by name: the two shipped ones, or an ablation's or the counting kernels
    /// (`trace::trace_kernel` picks; these are made on first use).
    pub(crate) fn trace_named(&self, ctx: &Context, name: &str) -> Result<&Kernel> {
        if name.starts_with("trace_f64") && !ctx.float64_enabled() {
            return Err(crate::Error::Invalid(
                "trace=f64, trace=f64prefetch and trace=f64wide need a device created with shaderFloat64 \
                 (KDTREE_F64=1, or a device whose shipped trace is the f64 one, where the device offers it, without \
                 KDTREE_NO_F64=1)"
                    .into(),
            ));
        }
        let slot = match name {
            "trace" => return Ok(&self.trace),
            "trace_leaf" => return Ok(&self.trace_leaf),
            "trace_leaf_boxes" => return Ok(&self.trace_leaf_boxes),
            _ => LAZY_TRACE
                .iter()
                .position(|&n| n == name)
                .ok_or_else(|| crate::Error::Invalid(format!("no trace kernel '{name}'")))?,
        };
        let cell = &self.variants[slot];
        if cell.get().is_none() {
            let _ = cell.set(make(ctx, name)?);
        }
        Ok(cell.get().expect("set above"))
    }
}

impl Kernels {
    /// Creates every pipeline on `ctx`, after checking every kernel of the tables against the
    /// device's limits (an error names all that do not fit).
    pub fn new(ctx: &Context) -> Result<Kernels> {
        check_table(ctx, &[TABLE, build::TABLE, build::TEST_TABLE])?;
        Ok(Kernels {
            trace: make(ctx, "trace")?,
            trace_leaf: make(ctx, if ctx.f64_trace() { "trace_f64" } else { "trace_leaf" })?,
            trace_leaf_boxes: make(ctx, if ctx.f64_trace() { "trace_f64_boxes" } else { "trace_boxes" })?,
            shade: make(ctx, "shade")?,
            composite: make(ctx, "composite")?,
            layout_probe: make(ctx, "layout_probe")?,
            tlas: tlas::TlasKernels::new(ctx)?,
            build: build::BuildKernels::checked(ctx)?,
            variants: Default::default(),
        })
    }
}
