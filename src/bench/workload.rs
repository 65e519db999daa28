//! The ray workload of `bench`, like for like: three ray buffers on the device (primary camera rays in
//! 8x8-tile order; one shadow ray per primary hit toward the light; one cosine-distributed diffuse
//! bounce ray per primary hit, from a fixed seed), made once per scene from the first tree's primary
//! hits, then traced unchanged by every configuration and by the driver's pipeline (the same f32
//! origins, directions, tmin and tmax). A sample of whole 8x8 tiles of each buffer is checked against
//! the f64 brute force.
use crate::gpu_types::{GpuHit, GpuRay, ShadePush, KD_FAULT, SHADE_FLAG_ALL_HITS, SHADE_FLAG_DIFFUSE};
use crate::kernels::trace::{record_trace_with, trace_kernel, SceneRefs, TraceVariant};
use crate::render::reference::{closest_hits, RefHit};
use crate::render::{self, VerifyReport};
use crate::scene::{Camera, Mesh};
use crate::vk::{Buffer, BufferUsage, Timestamps};
use crate::{Gpu, Result};

/// The three kinds of ray in the workload.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// Camera rays, closest hit.
    Primary,
    /// Toward the point light, any hit.
    Shadow,
    /// Cosine-distributed bounce rays, closest hit.
    Diffuse,
    /// The `no-shadow-skip` ablation's shadow rays: one for every primary hit, lit or not (made on
    /// first use; not traced by the driver).
    ShadowAll,
}

impl RayKind {
    /// The workload's three, as every configuration and the driver trace them.
    pub const ALL: [RayKind; 3] = [RayKind::Primary, RayKind::Shadow, RayKind::Diffuse];

    /// Shadow rays stop at the first hit.
    pub fn any_hit(self) -> bool {
        matches!(self, RayKind::Shadow | RayKind::ShadowAll)
    }
}

/// One ray buffer of the workload.
struct RaySet {
    rays: Buffer,
    active: u64,
    truth: Vec<Option<RefHit>>,
}

/// Seed of the diffuse rays (one fixed stream, so every run traces the same rays).
pub const DIFFUSE_SEED: u32 = 0x6b64_7472;

/// Side of the square tiles the sample is taken in (the order of `render::camera_rays`).
const TILE: usize = 64;

/// Ray buffers, counts and the f64 truth of the sample.
pub struct Workload {
    /// Rays per buffer (width x height).
    pub n: u32,
    /// Indices of the sampled rays (whole tiles, evenly spaced).
    pub sample: Vec<u32>,
    /// The primary hits of the tree the workload was made from (for the anchors' agreement).
    pub primary_hits: Vec<GpuHit>,
    sets: [Option<RaySet>; 4],
    shade: ShadePush,
    primary_hit_buf: Buffer,
    hits: Buffer,
    ts: Timestamps,
}

impl Workload {
    /// Makes the three buffers for `cam` at `width` x `height` from `scene`'s primary hits, and the
    /// truth of about `verify` rays of each (0: none).
    pub fn new(
        g: &Gpu,
        mesh: &Mesh,
        scene: SceneRefs,
        cam: &Camera,
        width: u32,
        height: u32,
        verify: u32,
    ) -> Result<Workload> {
        let ctx = &g.ctx;
        let n = render::check_size(ctx, width, height)? as u32;
        let (primary, _) = render::camera_rays(cam, width, height);
        let primary_rays = Buffer::from_slice(ctx, "workload primary rays", &primary)?;
        let hit_bytes = crate::vk::rt::hit_bytes(n as u64);
        let primary_hit_buf = Buffer::new(ctx, "workload primary hits", hit_bytes, BufferUsage::Storage)?;
        let hits = Buffer::new(ctx, "workload hits", hit_bytes, BufferUsage::Storage)?;
        let ts = Timestamps::new(ctx, 2)?;
        let k = trace_kernel(&g.kernels, ctx, TraceVariant::Shipped, &scene, false)?;
        render::trace_buffer(ctx, k, scene, &primary_rays, n, false, &primary_hit_buf, &ts)?;
        let primary_hits: Vec<GpuHit> = ctx.read(&primary_hit_buf, n as usize)?;
        if let Some(i) = primary_hits.iter().position(|h| h.prim == KD_FAULT || h.prim == crate::gpu_types::SENTINEL) {
            return Err(crate::Error::Gpu(format!("primary ray {i} of the workload faulted or was never traced")));
        }
        let light = render::default_light(mesh);
        let shade = ShadePush {
            light: light.extend(render::LIGHT_INTENSITY).into(),
            eye: cam.eye.extend(0.0).into(),
            ray_count: n,
            width,
            height,
            seed: DIFFUSE_SEED,
            ..Default::default()
        };
        let sample = sample_tiles(n as usize, verify as usize * verify as usize);
        let mut w =
            Workload { n, sample, primary_hits, sets: [None, None, None, None], shade, primary_hit_buf, hits, ts };
        w.sets[0] = Some(w.set(mesh, primary_rays, &primary));
        for k in [RayKind::Shadow, RayKind::Diffuse] {
            w.make(g, mesh, scene, k)?;
        }
        Ok(w)
    }

    fn set(&self, mesh: &Mesh, rays: Buffer, host: &[GpuRay]) -> RaySet {
        let active = host.iter().filter(|r| r.dir_tmax[3] >= r.org_tmin[3]).count() as u64;
        let s: Vec<GpuRay> = self.sample.iter().map(|&i| host[i as usize]).collect();
        RaySet { rays, active, truth: closest_hits(mesh, &s, TILE) }
    }

    /// Makes a secondary kind's rays from the primary hits (shade.comp), and their truth.
    fn make(&mut self, g: &Gpu, mesh: &Mesh, scene: SceneRefs, kind: RayKind) -> Result<()> {
        let ctx = &g.ctx;
        let mut push = self.shade;
        push.flags = match kind {
            RayKind::Diffuse => SHADE_FLAG_DIFFUSE,
            RayKind::ShadowAll => SHADE_FLAG_ALL_HITS,
            _ => 0,
        };
        let bytes = self.n as u64 * std::mem::size_of::<GpuRay>() as u64;
        let rays = Buffer::new(ctx, "workload secondary rays", bytes, BufferUsage::Storage)?;
        render::shade_rays(ctx, &g.kernels, scene, &self.primary_hit_buf, &rays, &push)?;
        let host: Vec<GpuRay> = ctx.read(&rays, self.n as usize)?;
        self.sets[kind as usize] = Some(self.set(mesh, rays, &host));
        Ok(())
    }

    /// Makes `kind`'s buffer if it is not there yet (only `ShadowAll` is made on demand).
    pub fn ensure(&mut self, g: &Gpu, mesh: &Mesh, scene: SceneRefs, kind: RayKind) -> Result<()> {
        if self.sets[kind as usize].is_none() {
            self.make(g, mesh, scene, kind)?;
        }
        Ok(())
    }

    fn get(&self, kind: RayKind) -> &RaySet {
        self.sets[kind as usize].as_ref().expect("the workload's buffer is made (Workload::ensure)")
    }

    /// The device buffer of `kind`'s rays.
    pub fn rays(&self, kind: RayKind) -> &Buffer {
        &self.get(kind).rays
    }

    /// Rays of `kind` that are traced (inactive rays, tmax < tmin, are skipped).
    pub fn active(&self, kind: RayKind) -> u64 {
        self.get(kind).active
    }

    /// The rays of one kind, on the host (tests).
    pub fn read_rays(&self, g: &Gpu, kind: RayKind) -> Result<Vec<GpuRay>> {
        g.ctx.read(self.rays(kind), self.n as usize)
    }

    /// Traces one kind with the kd-tree in `scene` and the trace kernel `variant` (shadow rays: any
    /// hit unless `closest`): GPU ms, and the hits of the whole buffer when `read` (the sample's
    /// check needs them).
    pub fn trace(
        &self,
        g: &Gpu,
        scene: SceneRefs,
        kind: RayKind,
        variant: TraceVariant,
        closest: bool,
        read: bool,
    ) -> Result<(f64, Vec<GpuHit>)> {
        let any = kind.any_hit() && !closest;
        let k = trace_kernel(&g.kernels, &g.ctx, variant, &scene, false)?;
        let ms = render::trace_buffer(&g.ctx, k, scene, self.rays(kind), self.n, any, &self.hits, &self.ts)?;
        let hits = if read { self.read_hits(g)? } else { Vec::new() };
        Ok((ms, hits))
    }

    /// The traversal profile of one kind through `scene`'s tree (the counting kernel of the shipped
    /// path, or of the wide one for the `Wide` variants, of the boxes one for the `Boxes` variants:
    /// every other variant visits the same nodes and tests the same triangles): per traced ray,
    /// the mean interior steps, leaves visited, triangle tests and node records loaded, and the
    /// deepest stack.
    pub fn profile(&self, g: &Gpu, scene: SceneRefs, kind: RayKind, variant: TraceVariant) -> Result<TraceProfile> {
        let ctx = &g.ctx;
        let counted = match variant {
            TraceVariant::Wide | TraceVariant::F64Wide => TraceVariant::Wide,
            TraceVariant::Boxes | TraceVariant::F64Boxes => TraceVariant::Boxes,
            _ => TraceVariant::Shipped,
        };
        let (k, binds) = trace_kernel(&g.kernels, ctx, counted, &scene, true)?;
        let counts = Buffer::new(ctx, "trace counts", self.n as u64 * 16, BufferUsage::Storage)?;
        let push = crate::gpu_types::TracePush::for_buffer(self.n, kind.any_hit());
        ctx.submit("counted trace", |cmd| {
            ctx.cmd_fill(cmd, &counts, 0);
            ctx.cmd_fill(cmd, &self.hits, crate::gpu_types::SENTINEL);
            ctx.transfer_to_compute(cmd);
            record_trace_with(k, binds, cmd, scene, self.rays(kind), &self.hits, Some(&counts), &push);
            ctx.compute_to_transfer(cmd);
            Ok(())
        })?;
        let c: Vec<[u32; 4]> = ctx.read(&counts, self.n as usize)?;
        let traced = self.active(kind).max(1) as f64;
        let sum = |j: usize| c.iter().map(|v| v[j] as u64).sum::<u64>() as f64 / traced;
        // a ray's loop iterations: its interior steps and its triangle tests
        let work = |v: &[u32; 4]| v[0] as u64 + v[2] as u64;
        let (longest, lanes, total) = warp_work(&c, work);
        // (w: the deepest stack in the low 8 bits, the records loaded above them)
        let loads = c.iter().map(|v| (v[3] >> 8) as u64).sum::<u64>() as f64 / traced;
        Ok(TraceProfile {
            steps: sum(0),
            leaves: sum(1),
            tests: sum(2),
            loads,
            longest_loads: c.iter().map(|v| v[3] >> 8).max().unwrap_or(0) as u64,
            deepest_stack: c.iter().map(|v| v[3] & 255).max().unwrap_or(0),
            longest,
            lane_use: if lanes == 0 { 1.0 } else { total as f64 / lanes as f64 },
        })
    }

    /// The hit buffer the last trace wrote (`trace` and the driver's trace write there).
    pub fn hit_buffer(&self) -> &Buffer {
        &self.hits
    }

    /// The whole hit buffer, checked for the sentinel (a ray the trace never wrote).
    pub fn read_hits(&self, g: &Gpu) -> Result<Vec<GpuHit>> {
        let hits: Vec<GpuHit> = g.ctx.read(&self.hits, self.n as usize)?;
        if let Some(i) = hits.iter().position(|h| h.prim == crate::gpu_types::SENTINEL) {
            return Err(crate::Error::Gpu(format!("hit {i} of the workload was never written")));
        }
        Ok(hits)
    }

    /// The sample's hits against the truth: the verify rules for closest-hit kinds; for shadow rays
    /// (any hit) only whether something is hit in (tmin, tmax). Examples name rays by their place
    /// in the sample.
    pub fn check(&self, kind: RayKind, hits: &[GpuHit]) -> VerifyReport {
        let got: Vec<GpuHit> = self.sample.iter().map(|&i| hits[i as usize]).collect();
        render::compare_with(&got, &self.get(kind).truth, kind.any_hit())
    }
}

/// Traversal counts per traced ray (`Workload::profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TraceProfile {
    /// Interior nodes visited.
    pub steps: f64,
    /// Leaves visited.
    pub leaves: f64,
    /// Ray/triangle tests.
    pub tests: f64,
    /// Node records loaded (the kd-tree's chain of dependent loads, triangles aside).
    pub loads: f64,
    /// The most node records any ray loaded.
    pub longest_loads: u64,
    /// The deepest traversal stack of any ray.
    pub deepest_stack: u32,
    /// The most loop iterations (interior steps + triangle tests) of any ray: where few rays are
    /// live (a sparse shadow workload), the trace takes at least this chain of dependent loads.
    pub longest: u64,
    /// The iterations the rays do over what 32-wide warps of consecutive rays issue (each warp as
    /// long as its longest ray, over all 32 lanes; warps with no work left out): 1 when every lane
    /// of a warp works as long as the others.
    pub lane_use: f64,
}

/// The longest ray's work, the lane-iterations 32-ray warps issue (the sum over the warps with any
/// work of 32 times their longest ray's work) and the rays' work in all.
pub(crate) fn warp_work(c: &[[u32; 4]], work: impl Fn(&[u32; 4]) -> u64) -> (u64, u64, u64) {
    let (mut longest, mut lanes, mut total) = (0u64, 0u64, 0u64);
    for w in c.chunks(32) {
        let (m, s) = w.iter().map(&work).fold((0, 0), |(m, s), x| (m.max(x), s + x));
        longest = longest.max(m);
        lanes += 32 * m;
        total += s;
    }
    (longest, lanes, total)
}

/// About `want` indices of `0..n` in whole tiles of `TILE` consecutive rays, evenly spaced.
pub(crate) fn sample_tiles(n: usize, want: usize) -> Vec<u32> {
    if want == 0 || n == 0 {
        return Vec::new();
    }
    let tiles = n.div_ceil(TILE);
    let take = want.div_ceil(TILE).clamp(1, tiles);
    let mut out = Vec::with_capacity(take * TILE);
    for j in 0..take {
        let t = j * tiles / take;
        out.extend((t * TILE..((t + 1) * TILE).min(n)).map(|i| i as u32));
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn sample_takes_whole_tiles_spread_over_the_buffer() {
        let s = super::sample_tiles(1000 * 64, 128);
        assert_eq!(s.len(), 128);
        assert_eq!(&s[..64], &(0..64).collect::<Vec<u32>>()[..]);
        assert_eq!(s[64], 500 * 64);
        assert_eq!(super::sample_tiles(100, 1 << 20).len(), 100);
        assert!(super::sample_tiles(100, 0).is_empty());
    }

    #[test]
    fn warp_work_counts_each_warp_as_long_as_its_longest_ray() {
        // warp 0: one ray of 10 steps + 5 tests among idle lanes; warp 1: idle; warp 2 (8 rays):
        // 3 and 4 iterations
        let mut c = vec![[0u32; 4]; 72];
        c[7] = [10, 2, 5, 3];
        c[64] = [3, 0, 0, 0];
        c[71] = [1, 1, 3, 1];
        let (longest, lanes, total) = super::warp_work(&c, |v| v[0] as u64 + v[2] as u64);
        assert_eq!((longest, lanes, total), (15, 32 * 15 + 32 * 4, 15 + 3 + 4));
    }
}
