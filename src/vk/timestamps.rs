//! GPU timestamp queries: `write` marks a point after all prior work, `read_ms` turns ticks into
//! milliseconds with the device's timestamp period.
use super::{vk_err, Cmd, Context, Device};
use crate::{Error, Result};
use ash::vk;
use std::sync::Arc;

/// A pool of queries of one type (timestamps here; the driver's acceleration-structure sizes in
/// rt.rs): creation, reset, reading `u64` results, and destruction deferred past the GPU's use.
pub(crate) struct QueryPool {
    pub(crate) pool: vk::QueryPool,
    count: u32,
    what: &'static str,
    pub(crate) dev: Arc<Device>,
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        let pool = self.pool;
        self.dev.retire(Box::new(move |d| unsafe { d.raw.destroy_query_pool(pool, None) }));
    }
}

impl QueryPool {
    /// A pool of `count` queries of type `ty`; `what` names its results in errors.
    pub(crate) fn new(ctx: &Context, ty: vk::QueryType, count: u32, what: &'static str) -> Result<QueryPool> {
        let ci = vk::QueryPoolCreateInfo::default().query_type(ty).query_count(count);
        let pool = unsafe { ctx.dev.raw.create_query_pool(&ci, None) }.map_err(vk_err("vkCreateQueryPool"))?;
        Ok(QueryPool { pool, count, what, dev: ctx.dev.clone() })
    }
    /// Records a reset of every query.
    pub(crate) fn reset(&self, cmd: Cmd) {
        unsafe { self.dev.raw.cmd_reset_query_pool(cmd.0, self.pool, 0, self.count) };
    }
    /// The first `n` results, after the submission that wrote them completed.
    pub(crate) fn read(&self, n: u32) -> Result<Vec<u64>> {
        let mut data = vec![0u64; n as usize];
        // no WAIT: a query that was never submitted would wait forever; after the submission's
        // fence every query it wrote is available, so NOT_READY means it has not run (yet)
        let r = unsafe { self.dev.raw.get_query_pool_results(self.pool, 0, &mut data, vk::QueryResultFlags::TYPE_64) };
        match r {
            Ok(()) => Ok(data),
            Err(vk::Result::NOT_READY) => {
                Err(Error::Invalid(format!("{} read before the submission that writes them completed", self.what)))
            }
            Err(vk::Result::ERROR_DEVICE_LOST) => {
                if let Some(s) = &self.dev.submitter {
                    s.note_device_lost("vkGetQueryPoolResults");
                }
                Err(Error::DeviceLost { what: format!("reading {}", self.what) })
            }
            Err(e) => Err(vk_err("vkGetQueryPoolResults")(e)),
        }
    }
}

/// A pool of GPU timestamp queries.
pub struct Timestamps {
    q: QueryPool,
}

impl Timestamps {
    /// A pool of `count` timestamps.
    pub fn new(ctx: &Context, count: u32) -> Result<Timestamps> {
        Ok(Timestamps { q: QueryPool::new(ctx, vk::QueryType::TIMESTAMP, count, "GPU timestamps")? })
    }
    /// How many timestamps the pool holds.
    pub fn capacity(&self) -> u32 {
        self.q.count
    }
    /// Records a reset of every query.
    pub fn reset(&self, cmd: Cmd) {
        self.q.reset(cmd)
    }
    /// Records a timestamp after all prior work.
    pub fn write(&self, cmd: Cmd, index: u32) {
        debug_assert!(index < self.q.count);
        let d = &self.q.dev.raw;
        unsafe { d.cmd_write_timestamp(cmd.0, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.q.pool, index) };
    }
    /// Milliseconds between each written timestamp and timestamp 0 (first `n` entries).
    pub fn read_ms(&self, n: u32) -> Result<Vec<f64>> {
        let data = self.q.read(n)?;
        let bits = self.q.dev.timestamp_valid_bits;
        let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
        let period = self.q.dev.limits.timestamp_period as f64;
        Ok(data.iter().map(|&t| ((t.wrapping_sub(data[0])) & mask) as f64 * period * 1e-6).collect())
    }
}
