//! How much GPU memory the context holds and may still take. Every `Buffer` is counted when it is
//! allocated and when it is freed; a build checks the total it needs against what is available
//! before it allocates anything, so a scene too large for the device fails with an error naming
//! both figures instead of failing half-way (or, on drivers that over-commit, losing the device).
//!
//! Available = the least of: the context's own limit (`set_memory_limit`) less what it holds; the
//! device-local heap's live budget less its usage (VK_EXT_memory_budget, where the device has it),
//! or else the heap's size less what we hold.
use super::submit::lock;
use super::Context;
use crate::{Error, Result};
use ash::vk;
use std::sync::atomic::Ordering;

/// What the context holds of the device's memory, and what is left for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MemoryReport {
    /// Bytes of the context's live buffers.
    pub allocated_bytes: u64,
    /// Bytes of the memory blocks gpu-allocator holds (allocated plus free space in its blocks).
    pub reserved_bytes: u64,
    /// Bytes a new allocation may still take (see the module notes).
    pub available_bytes: u64,
    /// Size of the device-local heap the buffers come from.
    pub heap_bytes: u64,
    /// The heap's budget for this process (VK_EXT_memory_budget), where the device reports one.
    pub heap_budget_bytes: Option<u64>,
    /// The context's own limit (`Context::set_memory_limit`), if set.
    pub limit_bytes: Option<u64>,
}

impl Context {
    /// Caps the bytes of buffers the context (and every clone of it) may hold: beyond it builds and
    /// allocations fail with `Error::OutOfMemory` naming the bytes needed and available. `None`
    /// lifts the cap. For an engine that gives the crate a share of the device, and for tests.
    pub fn set_memory_limit(&self, bytes: Option<u64>) {
        self.dev.memory_limit.store(bytes.unwrap_or(u64::MAX), Ordering::Relaxed);
    }

    /// What the context holds and may still allocate.
    pub fn memory_report(&self) -> MemoryReport {
        let d = &self.dev;
        let (available, budget) = self.available();
        let limit = d.memory_limit.load(Ordering::Relaxed);
        MemoryReport {
            allocated_bytes: d.allocated.load(Ordering::Relaxed),
            reserved_bytes: lock(&d.allocator).generate_report().total_reserved_bytes,
            available_bytes: available,
            heap_bytes: d.device_local_bytes,
            heap_budget_bytes: budget,
            limit_bytes: (limit != u64::MAX).then_some(limit),
        }
    }

    /// Bytes a new allocation may take, and the heap's budget where the device reports one.
    fn available(&self) -> (u64, Option<u64>) {
        let d = &self.dev;
        let allocated = d.allocated.load(Ordering::Relaxed);
        let limit = d.memory_limit.load(Ordering::Relaxed);
        let budget = d.memory_budget_ext.then(|| {
            let mut b = vk::PhysicalDeviceMemoryBudgetPropertiesEXT::default();
            let mut p2 = vk::PhysicalDeviceMemoryProperties2::default().push_next(&mut b);
            unsafe { d.instance.get_physical_device_memory_properties2(d.physical, &mut p2) };
            let h = d.device_heap as usize;
            (b.heap_budget[h], b.heap_usage[h])
        });
        // (the heap's usage counts our allocator's blocks whole, free space in them too: so this
        // errs on the side of refusing, never of over-committing)
        let device_left = match budget {
            Some((budget, usage)) => budget.saturating_sub(usage),
            None => d.device_local_bytes.saturating_sub(allocated),
        };
        (device_left.min(limit.saturating_sub(allocated)), budget.map(|b| b.0))
    }

    /// `Err(OutOfMemory)` naming `what`, the bytes it needs and the bytes available, unless `bytes`
    /// fit what the context may still allocate.
    pub fn check_memory(&self, what: &str, bytes: u64) -> Result<()> {
        if bytes <= self.available().0 {
            return Ok(());
        }
        let r = self.memory_report();
        if bytes > r.available_bytes {
            let mut why = format!(
                "needs {bytes} bytes, {} bytes available (the context holds {}",
                r.available_bytes, r.allocated_bytes
            );
            if let Some(l) = r.limit_bytes {
                why += &format!(", its memory limit is {l}");
            }
            match r.heap_budget_bytes {
                Some(b) => why += &format!(", the device-local heap's budget is {b} of {} bytes)", r.heap_bytes),
                None => why += &format!(", the device-local heap has {} bytes)", r.heap_bytes),
            }
            return Err(Error::OutOfMemory { what: what.to_string(), why });
        }
        Ok(())
    }

    /// The cheap check every allocation makes: the context's own limit only (the device's budget
    /// is checked for whole builds by `check_memory`; the allocator reports what the driver refuses).
    pub(crate) fn check_limit(&self, what: &str, bytes: u64) -> Result<()> {
        let d = &self.dev;
        let limit = d.memory_limit.load(Ordering::Relaxed);
        if limit == u64::MAX {
            return Ok(());
        }
        let held = d.allocated.load(Ordering::Relaxed);
        if held.saturating_add(bytes) > limit {
            return Err(Error::OutOfMemory {
                what: what.to_string(),
                why: format!(
                    "needs {bytes} bytes, {} bytes available (the context holds {held}, its memory limit is {limit})",
                    limit.saturating_sub(held)
                ),
            });
        }
        Ok(())
    }
}
