//! One-shot submissions that many threads may make at once on one context.
//!
//! Vulkan requires a command pool (and the command buffers from it), a fence and a queue to be
//! externally synchronized. So each submission takes a *slot* (its own command pool, command buffer
//! and fence) from a free list, records into it on the calling thread, and submits under the queue
//! lock; only `vkQueueSubmit` itself is serialized, the recording and the waits run in parallel.
//! For a context over an engine's queue the lock can be the engine's own (`QueueLock`).
//!
//! Waits are bounded: a fence that has not signalled after the context's wait limit returns
//! `Error::Timeout` naming the submission, and a lost device returns `Error::DeviceLost`. Either one
//! *poisons* the context: every later submission fails with the reason, and the slot whose work may
//! still be pending is set aside (never reset, reused or freed while the GPU may use it) until the
//! context is dropped.
use super::vk_err;
use crate::{Error, Result};
use ash::vk;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// The lock that serializes submissions to one `VkQueue`. A context over an engine's queue takes
/// the engine's lock (`Context::from_raw`), so the engine's own submissions and ours never overlap.
pub type QueueLock = Arc<Mutex<()>>;

/// The wait limit when none is set: a whole build of the largest shared scene (871k triangles) on
/// lavapipe with the validation layer on, with room to spare (ROBUSTNESS.md gives the figures).
pub const DEFAULT_WAIT_LIMIT: Duration = Duration::from_secs(120);

/// `KDTREE_WAIT_LIMIT_MS` overrides the default wait limit (for slow drivers, or to force timeouts).
fn initial_limit_ns() -> u64 {
    std::env::var("KDTREE_WAIT_LIMIT_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
        .map(|ms| ms.saturating_mul(1_000_000))
        .unwrap_or(DEFAULT_WAIT_LIMIT.as_nanos() as u64)
}

/// A command pool with one primary command buffer and a fence, used by one submission at a time.
struct Slot {
    pool: vk::CommandPool,
    cb: vk::CommandBuffer,
    fence: vk::Fence,
}

/// Locks a mutex even if a thread panicked while holding it (the data is a plain list or a unit).
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

pub(crate) struct Submitter {
    queue: vk::Queue,
    queue_family: u32,
    queue_lock: QueueLock,
    free: Mutex<Vec<Slot>>,
    /// slots whose submission may still be pending (after a timeout or a lost device)
    stranded: Mutex<Vec<Slot>>,
    poison: Mutex<Option<String>>,
    limit_ns: AtomicU64,
    count: AtomicU64,
}

impl Submitter {
    pub(crate) fn new(queue: vk::Queue, queue_family: u32, queue_lock: Option<QueueLock>) -> Submitter {
        Submitter {
            queue,
            queue_family,
            queue_lock: queue_lock.unwrap_or_default(),
            free: Mutex::new(Vec::new()),
            stranded: Mutex::new(Vec::new()),
            poison: Mutex::new(None),
            limit_ns: AtomicU64::new(initial_limit_ns()),
            count: AtomicU64::new(0),
        }
    }

    pub(crate) fn queue_lock(&self) -> QueueLock {
        self.queue_lock.clone()
    }

    pub(crate) fn set_limit(&self, d: Duration) {
        self.limit_ns.store(d.as_nanos().min(u64::MAX as u128) as u64, Ordering::Relaxed);
    }

    pub(crate) fn limit(&self) -> Duration {
        Duration::from_nanos(self.limit_ns.load(Ordering::Relaxed))
    }

    /// Why the context can no longer submit, if it cannot.
    pub(crate) fn poisoned(&self) -> Option<String> {
        lock(&self.poison).clone()
    }

    fn set_poison(&self, why: String) {
        let mut p = lock(&self.poison);
        if p.is_none() {
            *p = Some(why);
        }
    }

    pub(crate) fn poisoned_error(&self) -> Option<Error> {
        self.poisoned().map(Error::ContextUnusable)
    }

    /// Marks the context unusable after a device loss seen outside `submit` (a query, a map).
    pub(crate) fn note_device_lost(&self, call: &str) {
        self.set_poison(format!("the device was lost (reported by {call})"));
    }

    fn take_slot(&self, dev: &ash::Device) -> Result<Slot> {
        if let Some(s) = lock(&self.free).pop() {
            return Ok(s);
        }
        let pool_ci = vk::CommandPoolCreateInfo::default()
            .queue_family_index(self.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        let pool = unsafe { dev.create_command_pool(&pool_ci, None) }.map_err(vk_err("vkCreateCommandPool"))?;
        let ai = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let cb = match unsafe { dev.allocate_command_buffers(&ai) } {
            Ok(v) => v[0],
            Err(e) => {
                unsafe { dev.destroy_command_pool(pool, None) };
                return Err(vk_err("vkAllocateCommandBuffers")(e));
            }
        };
        let fence = match unsafe { dev.create_fence(&vk::FenceCreateInfo::default(), None) } {
            Ok(f) => f,
            Err(e) => {
                unsafe { dev.destroy_command_pool(pool, None) };
                return Err(vk_err("vkCreateFence")(e));
            }
        };
        Ok(Slot { pool, cb, fence })
    }

    /// A slot whose work is done goes back to the free list (reset, so the next user starts clean);
    /// one that cannot be reset is destroyed.
    fn give_back(&self, dev: &ash::Device, s: Slot) {
        let ok = unsafe { dev.reset_command_pool(s.pool, vk::CommandPoolResetFlags::empty()) }.is_ok()
            && unsafe { dev.reset_fences(&[s.fence]) }.is_ok();
        if ok {
            lock(&self.free).push(s);
        } else {
            unsafe { destroy(dev, s) };
        }
    }

    /// Records with `f`, submits and waits (bounded). `what` names the submission in errors.
    pub(crate) fn run<R>(
        &self,
        dev: &ash::Device,
        what: &str,
        f: impl FnOnce(vk::CommandBuffer) -> Result<R>,
    ) -> Result<R> {
        if let Some(e) = self.poisoned_error() {
            return Err(e);
        }
        let s = self.take_slot(dev)?;
        let recorded: Result<R> = (|| {
            let bi = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            unsafe { dev.begin_command_buffer(s.cb, &bi) }.map_err(vk_err("vkBeginCommandBuffer"))?;
            let r = f(s.cb);
            unsafe { dev.end_command_buffer(s.cb) }.map_err(vk_err("vkEndCommandBuffer"))?;
            r
        })();
        let r = match recorded {
            Ok(r) => r,
            Err(e) => {
                // nothing was submitted: the slot is idle
                self.give_back(dev, s);
                return Err(e);
            }
        };
        let n = self.count.fetch_add(1, Ordering::Relaxed) + 1;
        let cbs = [s.cb];
        let si = [vk::SubmitInfo::default().command_buffers(&cbs)];
        let submitted = {
            let _q = lock(&self.queue_lock);
            // checked again under the lock: another thread may have lost the device meanwhile
            match self.poisoned_error() {
                Some(e) => Err(e),
                None => unsafe { dev.queue_submit(self.queue, &si, s.fence) }.map_err(|e| match e {
                    vk::Result::ERROR_DEVICE_LOST => {
                        self.note_device_lost("vkQueueSubmit");
                        Error::DeviceLost { what: format!("{what} (submission {n})") }
                    }
                    e => vk_err("vkQueueSubmit")(e),
                }),
            }
        };
        if let Err(e) = submitted {
            // a failed vkQueueSubmit leaves the command buffer unsubmitted
            self.give_back(dev, s);
            return Err(e);
        }
        let limit = self.limit_ns.load(Ordering::Relaxed);
        match unsafe { dev.wait_for_fences(&[s.fence], true, limit) } {
            Ok(()) => {
                self.give_back(dev, s);
                Ok(r)
            }
            Err(vk::Result::TIMEOUT) => {
                let ms = limit as f64 * 1e-6;
                self.set_poison(format!("submission {n} ({what}) did not finish within the wait limit of {ms:.3} ms"));
                lock(&self.stranded).push(s);
                Err(Error::Timeout { what: format!("{what} (submission {n})"), limit_ms: ms })
            }
            Err(vk::Result::ERROR_DEVICE_LOST) => {
                self.note_device_lost("vkWaitForFences");
                lock(&self.stranded).push(s);
                Err(Error::DeviceLost { what: format!("{what} (submission {n})") })
            }
            Err(e) => {
                self.set_poison(format!("vkWaitForFences failed with {e:?} on submission {n} ({what})"));
                lock(&self.stranded).push(s);
                Err(vk_err("vkWaitForFences")(e))
            }
        }
    }

    /// Destroys every slot. `idle`: the device was waited idle, so stranded slots are done too;
    /// otherwise a stranded slot is destroyed only once its fence has signalled (else it leaks:
    /// destroying what the GPU may still use is worse than a leak).
    /// Returns whether every stranded submission is known to be done.
    pub(crate) unsafe fn destroy_all(&mut self, dev: &ash::Device, idle: bool) -> bool {
        for s in lock(&self.free).drain(..) {
            destroy(dev, s);
        }
        let limit = self.limit_ns.load(Ordering::Relaxed);
        let mut all_done = true;
        for s in lock(&self.stranded).drain(..) {
            if idle || dev.wait_for_fences(&[s.fence], true, limit).is_ok() {
                destroy(dev, s);
            } else {
                all_done = false;
            }
        }
        all_done
    }
}

unsafe fn destroy(dev: &ash::Device, s: Slot) {
    dev.destroy_fence(s.fence, None);
    dev.destroy_command_pool(s.pool, None);
}
