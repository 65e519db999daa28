//! The GPU's clocks before a timed series: a warm-up that keeps the GPU fully busy until a fixed
//! amount of arithmetic (clock_probe.comp) takes as long as in the submission before it, and a
//! probe that tells, as a ratio to the fastest it has seen, how far below its best clock the GPU
//! ran a series.
//!
//! Why: a GPU's driver picks its clocks from how busy it has been. A series of builds, each a
//! submission and a host wait, keeps it partly busy, and the driver held the H200 at about 1600
//! MHz through the first such series of a process while every later series (after the traces,
//! which keep it busy) ran at 1980 (BENCHMARKS.md, thirty-first session): the first scene's first
//! row measured the clocks, not the build. The warm-up brings the GPU to the clocks the rest of
//! the process runs at before every configuration's series (ours and the driver's alike), and the
//! probe after each series reports the clock it ended at, so a row measured at lower clocks says
//! so (`BenchRow::clock_ratio`).
use crate::vk::{Buffer, BufferUsage, Context, Kernel, Timestamps};
use crate::Result;
use std::time::Instant;

/// Workgroups of a probe dispatch (256 threads each: about two threads for every lane of an H100
/// or H200, so every SM is busy).
pub const PROBE_GROUPS: u32 = 1024;
/// A probe dispatch's target time on the GPU, milliseconds (its iterations are calibrated to it).
const PROBE_MS: f64 = 1.0;
/// Dispatches a warm-up submission holds (about 25 ms of GPU work: short host waits).
const WARM_DISPATCHES: u32 = 25;
/// The warm-up ends where a submission's dispatches take within this fraction of the previous
/// submission's and of the fastest seen...
const STEADY: f64 = 0.01;
/// ...or after this many seconds.
const WARM_MAX_SECONDS: f64 = 5.0;
/// The process's first warm-up (no best clock known yet) runs at least this long: from idle the
/// H100's clocks climb in steps and hold some for a second or more (BENCHMARKS.md, thirty-seventh
/// session), so two steady submissions there are not yet the best clock.
const FIRST_WARM_SECONDS: f64 = 2.0;

/// The probe kernel and what it has measured in this process.
pub struct Clock {
    kernel: Kernel,
    out: Buffer,
    ts: Timestamps,
    groups: u32,
    iterations: u32,
    /// The fastest dispatch seen, ms (the best clock seen; f64::MAX until the first warm-up).
    best_ms: f64,
}

impl Clock {
    /// The probe over `groups` workgroups, its iterations calibrated to about `PROBE_MS` a
    /// dispatch on this device.
    pub fn new(ctx: &Context, groups: u32) -> Result<Clock> {
        let kernel = crate::kernels::make(ctx, "clock_probe")?;
        let out = Buffer::new(ctx, "clock probe", groups as u64 * 256 * 4, BufferUsage::Storage)?;
        let ts = Timestamps::new(ctx, 2)?;
        ctx.submit("clock probe outputs", |cmd| {
            ctx.cmd_fill(cmd, &out, crate::gpu_types::SENTINEL);
            ctx.transfer_to_compute(cmd);
            Ok(())
        })?;
        let mut c = Clock { kernel, out, ts, groups, iterations: 256, best_ms: f64::MAX };
        // (twice: the first dispatch may find the GPU at its idle clocks, a quarter or less of its best)
        for _ in 0..2 {
            let t = c.dispatch_ms(ctx, 1)?.max(1e-3);
            c.iterations = ((c.iterations as f64 * PROBE_MS / t) as u32).clamp(16, 1 << 22);
        }
        c.best_ms = f64::MAX;
        Ok(c)
    }

    /// Milliseconds a dispatch of `n` back to back in one submission (GPU timestamps).
    fn dispatch_ms(&mut self, ctx: &Context, n: u32) -> Result<f64> {
        let (k, out, ts, groups, it) = (&self.kernel, &self.out, &self.ts, self.groups, self.iterations);
        ctx.submit("clock probe", |cmd| {
            ts.reset(cmd);
            ts.write(cmd, 0);
            for i in 0..n {
                if i > 0 {
                    // (each dispatch writes the same outputs)
                    ctx.compute_to_compute(cmd);
                }
                k.bind(cmd, &[out], &it);
                k.dispatch_1d(cmd, groups as u64 * 256);
            }
            ts.write(cmd, 1);
            Ok(())
        })?;
        let ms = self.ts.read_ms(2)?[1] / n as f64;
        self.best_ms = self.best_ms.min(ms);
        Ok(ms)
    }

    /// Keeps the GPU busy with the probe until two submissions in a row take within `STEADY` of
    /// each other and of the fastest seen in this process (the first time, after at least
    /// `FIRST_WARM_SECONDS`; at most `WARM_MAX_SECONDS`). Returns the seconds spent.
    pub fn warm(&mut self, ctx: &Context) -> Result<f64> {
        let t0 = Instant::now();
        // (no best clock known yet: the calibration in `new` forgot its dispatches)
        let first = self.best_ms == f64::MAX;
        let mut last = f64::MAX;
        loop {
            let ms = self.dispatch_ms(ctx, WARM_DISPATCHES)?;
            let s = t0.elapsed().as_secs_f64();
            let steady = ms <= last * (1.0 + STEADY)
                && ms >= last * (1.0 - STEADY)
                && ms <= self.best_ms * (1.0 + STEADY)
                && (!first || s >= FIRST_WARM_SECONDS);
            if steady || s >= WARM_MAX_SECONDS {
                return Ok(t0.elapsed().as_secs_f64());
            }
            last = ms;
        }
    }

    /// Iterations of the chain a thread (calibrated in `new`).
    pub fn iterations(&self) -> u32 {
        self.iterations
    }

    /// What the last dispatch wrote, a value a thread (what its chain ends at; tests check it).
    pub fn outputs(&self, ctx: &Context) -> Result<Vec<f32>> {
        ctx.read(&self.out, self.groups as usize * 256)
    }

    /// One probe dispatch's time over the fastest seen: 1 at the best clock seen in this process,
    /// 1.2 where the GPU ran the probe 20% slower (its clocks about a sixth lower).
    pub fn probe(&mut self, ctx: &Context) -> Result<f64> {
        let ms = self.dispatch_ms(ctx, 1)?;
        Ok(ms / self.best_ms)
    }
}
