//! GPU passes. Each pass is a `Kernel` built from SPIR-V that build.rs compiled ahead of time; the
//! functions here only *record* into a command buffer they are given (binding, push constants,
//! dispatches) and say which barrier they expect before and leave after.
pub mod build;
pub mod build_twin;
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

/// What the ray-cast kernels (and `animate`'s deform pass) need; the builder's are in
/// `build::TABLE`. `Kernels::new` checks both tables against the device before making a pipeline.
pub const TABLE: &[KernelSpec] = &[
    KernelSpec { name: "trace", spv: spirv!("trace"), bindings: 6, push: TP, sizes: &[64], sized: false, bda: None },
    KernelSpec { name: "shade", spv: spirv!("shade"), bindings: 6, push: SP, sizes: &[64], sized: false, bda: None },
    KernelSpec {
        name: "composite",
        spv: spirv!("composite"),
        bindings: 8,
        push: SP,
        sizes: &[64],
        sized: false,
        bda: None,
    },
    KernelSpec {
        name: "layout_probe",
        spv: spirv!("layout_probe"),
        bindings: 1,
        push: 0,
        sizes: &[1],
        sized: false,
        bda: None,
    },
    KernelSpec { name: "deform", spv: spirv!("deform"), bindings: 2, push: DP, sizes: &[256], sized: false, bda: None },
    // the benchmark's ray-cast ablations and profile (`trace::TraceVariant`), made on first use
    KernelSpec {
        name: "trace_norefine",
        spv: spirv!("trace_norefine"),
        bindings: 6,
        push: TP,
        sizes: &[64],
        sized: false,
        bda: None,
    },
    KernelSpec {
        name: "trace_hwdiv",
        spv: spirv!("trace_hwdiv"),
        bindings: 6,
        push: TP,
        sizes: &[64],
        sized: false,
        bda: None,
    },
    KernelSpec {
        name: "trace_count",
        spv: spirv!("trace_count"),
        bindings: 7,
        push: TP,
        sizes: &[64],
        sized: false,
        bda: None,
    },
];

/// The pipeline of `TABLE`'s entry `name`.
pub(crate) fn make(ctx: &Context, name: &str) -> Result<Kernel> {
    let s = find_spec(TABLE, name)?;
    s.make(ctx, s.sizes[0], false)
}

/// Every pipeline the crate uses, created once per context.
pub struct Kernels {
    /// Traces rays (closest or any hit).
    pub trace: Kernel,
    /// Spawns shadow rays from primary hits.
    pub shade: Kernel,
    /// Pixel colours from primary and shadow hits.
    pub composite: Kernel,
    /// Writes every shared struct for the layout test.
    pub layout_probe: Kernel,
    build: build::BuildKernels,
    variants: [std::sync::OnceLock<Kernel>; 3],
}

impl Kernels {
    /// The GPU builder's pipelines.
    pub fn build(&self) -> &build::BuildKernels {
        &self.build
    }

    /// The trace kernel of a variant (the ablations' are made on first use).
    pub fn trace_variant(&self, ctx: &Context, v: trace::TraceVariant) -> Result<&Kernel> {
        use trace::TraceVariant as V;
        let (slot, name) = match v {
            V::Shipped => return Ok(&self.trace),
            V::NoRefine => (0, "trace_norefine"),
            V::HwDiv => (1, "trace_hwdiv"),
            V::Count => (2, "trace_count"),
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
            shade: make(ctx, "shade")?,
            composite: make(ctx, "composite")?,
            layout_probe: make(ctx, "layout_probe")?,
            build: build::BuildKernels::new(ctx)?,
            variants: Default::default(),
        })
    }
}
