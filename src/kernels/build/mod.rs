//! The GPU kd-tree builder: level by level, parallel over references, the whole build in one
//! submission with no CPU wait between levels (`record.rs` lists one level's passes and barriers).
//!
//! * `params`: what a user chooses (`BuildParams`: quality preset, SAH costs, leaf size, depth) and
//!   the resolved `Plan` of one build; `tuning`: the per-device hardware table (`expert::Tuning`);
//! * `capacity`: buffer capacities, the buffers, the device-limit check;
//! * `pipelines`: every kernel and shader variant;
//! * `record`: the passes of a build into one command buffer (the level recorder);
//! * `driver`: limits, memory, submit, read the state, grow and re-run on overflow, continue a
//!   paused build; read-back;
//! * `timing`: timestamps to per-phase and per-level ms;
//! * `harness` (feature `test-hooks`): single passes and one level, for the tests against the CPU
//!   twins.
//!
//! With the subtree pass (`SubtreePass`: on in the H100's row for every scene), a node of at most
//! `BUILD_SUBTREE_MAX` references is a leaf for the levels and goes on the subtree list; after the
//! last level one workgroup builds
//! each one's whole subtree (count, scan, copy: deterministic placement after the levels' nodes
//! and leaf references).
//!
//! Counts never leave the GPU: every per-level dispatch is `vkCmdDispatchIndirect` from arguments the
//! previous level wrote, so a level with no work costs a few empty dispatches. Buffers are sized ahead
//! from the triangle count; on overflow the GPU stops writing and flags it, and the driver re-runs
//! with larger buffers. A tree deeper than the levels recorded pauses before the first level
//! missing, and the driver continues it from there in another submission. Degenerate (zero-area)
//! triangles are dropped before level 0.
//!
//! Entry: vertex and index buffers readable by compute shaders. Exit: `tree` (header + nodes) and
//! `leaf_refs` written and visible to compute reads (the ray cast binds them directly).
mod capacity;
mod driver;
#[cfg(feature = "test-hooks")]
mod harness;
mod params;
mod pipelines;
mod record;
mod timing;
mod tuning;

pub use capacity::{Capacities, LevelBounds, LEVEL_MARGIN};
pub use driver::{
    build_mesh, build_mesh_on_gpu, build_mesh_with_capacities, build_on_gpu, build_with_capacities, read_tree,
    read_tree_buffers, GpuTree,
};
#[cfg(feature = "test-hooks")]
pub use harness::{passes, LevelOutputs};
pub use params::{BuildParams, Quality};
pub use pipelines::{BuildKernels, TABLE, TEST_TABLE};
pub use record::{BuildInput, CONTINUE_LEVELS};
pub use timing::{PhaseMs, PhaseTimes};

pub(crate) use capacity::{check_limits, Buffers};
pub(crate) use record::{paused_rest, record};
pub(crate) use timing::{phase_times, timestamp_count};

/// For measurement: the hardware tuning (chosen per device: `Tuning::for_device`), the ablation
/// switches, and the resolved `Plan` that the build functions take. `bench --config` reaches
/// everything here; an application needs none of it.
pub mod expert {
    #[cfg(feature = "test-hooks")]
    pub use super::params::TestFlags;
    pub use super::params::{Ablation, Plan};
    pub use super::tuning::{SubtreePass, Tuning};
}
