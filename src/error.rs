//! The library's error type. Every failure a user can cause (bad scene, bad camera, a scene too large
//! for the device) or meet (no Vulkan device, a validation message, out of GPU memory) is a variant with
//! a message that names the problem. The CLI prints it as `error: ...`.
use thiserror::Error;

#[derive(Debug, Error)]
/// Every failure of the library, each with a message naming the problem.
pub enum Error {
    /// A Vulkan call failed.
    #[error("Vulkan call {call} failed: {result}")]
    /// A Vulkan call failed.
    Vulkan {
        /// the Vulkan function
        call: &'static str,
        /// the VkResult it returned
        result: String,
    },
    /// No usable Vulkan device or driver.
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),
    /// The Khronos validation layer (enabled with KDTREE_VALIDATION=1) reported messages.
    #[error("validation layer reported {count} message(s); first: {first}")]
    /// The validation layer reported messages.
    Validation {
        /// how many messages
        count: usize,
        /// the first of them
        first: String,
    },
    /// GPU memory could not be allocated.
    #[error("GPU memory allocation failed for {what}: {why}")]
    /// GPU memory could not be allocated.
    OutOfMemory {
        /// what was being allocated
        what: String,
        /// the allocator's reason
        why: String,
    },
    /// A kernel needs more of the device than it has (shared memory, threads, bindings).
    #[error("device limits not met: {0}")]
    Limits(String),
    /// The input exceeds a limit of the device or of the implementation.
    #[error("too large: {0}")]
    TooLarge(String),
    /// The scene file could not be read or is not a valid triangle mesh.
    #[error("{0}")]
    Scene(String),
    /// An argument (camera, rays, sizes) is invalid.
    #[error("invalid input: {0}")]
    Invalid(String),
    /// The GPU reported a failure it detected itself (e.g. traversal faults).
    #[error("GPU fault: {0}")]
    Gpu(String),
    /// A submission did not finish within the context's wait limit (`Context::set_wait_limit`).
    /// The context is unusable afterwards: the work may still be pending on the GPU.
    #[error("GPU timeout: {what} did not finish within {limit_ms:.3} ms; this context can no longer be used")]
    Timeout {
        /// the submission that timed out
        what: String,
        /// the wait limit in ms
        limit_ms: f64,
    },
    /// The driver reported the device lost. The context is unusable afterwards.
    #[error("GPU device lost during {what}; this context can no longer be used")]
    DeviceLost {
        /// the submission during which the loss was reported
        what: String,
    },
    /// An earlier timeout or device loss made the context unusable; open a new one.
    #[error("this Vulkan context can no longer be used: {0}")]
    ContextUnusable(String),
    #[error("I/O: {0}")]
    /// A file could not be read or written.
    Io(#[from] std::io::Error),
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
