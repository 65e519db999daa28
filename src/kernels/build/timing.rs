//! GPU time of a build: the timestamps `record` writes (start, after compaction, five per level,
//! end) and the per-phase and per-level milliseconds they give.

/// GPU ms of each build phase, summed over levels (flattened into the JSON of `stats` and `bench`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PhaseMs {
    /// Bounds, zero-area test and compaction.
    pub bounds_ms: f64,
    /// Binning of large nodes' references.
    pub bin_ms: f64,
    /// Split selection (binned SAH for large nodes, exact sweep for small ones).
    pub split_ms: f64,
    /// Classification of references (with pass 1 of their scan).
    pub classify_ms: f64,
    /// The rest of the prefix sums, and node counts.
    pub scan_ms: f64,
    /// Emit and scatter.
    pub scatter_ms: f64,
    /// The subtree pass after the levels (both builds of every small subtree, their scan) and the
    /// header.
    pub subtree_ms: f64,
    /// Of `subtree_ms`: the counting pass (each subtree built and kept).
    pub subtree_count_ms: f64,
    /// Of `subtree_ms`: the roots' scan and subtree_end (the placement).
    pub subtree_place_ms: f64,
    /// The leaf-ordered triangle array the trace reads (leaf_tris.comp), after the build.
    pub leaf_tris_ms: f64,
}

impl PhaseMs {
    fn to_array(self) -> [f64; 10] {
        [
            self.bounds_ms,
            self.bin_ms,
            self.split_ms,
            self.classify_ms,
            self.scan_ms,
            self.scatter_ms,
            self.subtree_ms,
            self.subtree_count_ms,
            self.subtree_place_ms,
            self.leaf_tris_ms,
        ]
    }
    fn from_array(a: [f64; 10]) -> PhaseMs {
        PhaseMs {
            bounds_ms: a[0],
            bin_ms: a[1],
            split_ms: a[2],
            classify_ms: a[3],
            scan_ms: a[4],
            scatter_ms: a[5],
            subtree_ms: a[6],
            subtree_count_ms: a[7],
            subtree_place_ms: a[8],
            leaf_tris_ms: a[9],
        }
    }
    /// The per-phase medians of several builds (zero for none).
    pub fn median(all: &[PhaseMs]) -> PhaseMs {
        PhaseMs::from_array(std::array::from_fn(|i| {
            crate::stats::median(&mut all.iter().map(|p| p.to_array()[i]).collect::<Vec<_>>())
        }))
    }
}

/// GPU time of each phase, summed over levels, and per level, in ms.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PhaseTimes {
    /// Per-phase sums.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub phases: PhaseMs,
    /// Total GPU ms, `rerun_ms` and `continue_ms` included.
    pub total_ms: f64,
    /// GPU ms of the attempts that overflowed a capacity and ran again larger (`GpuTree::retries`).
    pub rerun_ms: f64,
    /// GPU ms of the submissions that continued a paused build (`GpuTree::continuations`; the
    /// phases are the first submission's).
    pub continue_ms: f64,
    /// per level with nodes: (bin, split, classify, scan, scatter) ms
    pub levels: Vec<[f64; 5]>,
    /// Levels recorded (the deepest possible, `max_depth + 1`); those past the last with nodes
    /// run empty indirect dispatches.
    pub recorded_levels: u32,
}

/// Timestamps one build of `levels` levels writes: start, after compaction, five per level, after
/// the subtree pass's counting pass and after its placement (`subtree_marks`), end (after the
/// subtree pass and the header); without `phases`, start and end.
pub(crate) fn timestamp_count(levels: u32, phases: bool) -> u32 {
    if phases {
        5 + TS_PER_LEVEL * levels
    } else {
        2
    }
}
pub(crate) const TS_PER_LEVEL: u32 = 5;

/// The two timestamps within the subtree pass of a phase-timestamped build of `levels` levels:
/// after its counting pass, after the roots' scan and subtree_end.
pub(crate) fn subtree_marks(levels: u32) -> [u32; 2] {
    [2 + TS_PER_LEVEL * levels, 3 + TS_PER_LEVEL * levels]
}

/// Per-phase times from the timestamps `record` wrote (the total only, without `phases`).
pub(crate) fn phase_times(t: &[f64], levels: u32, depth: u32, phases: bool) -> PhaseTimes {
    if !phases {
        return PhaseTimes { total_ms: t[1], recorded_levels: levels, ..Default::default() };
    }
    let mut times = PhaseTimes {
        phases: PhaseMs { bounds_ms: t[1], ..Default::default() },
        total_ms: t[timestamp_count(levels, true) as usize - 1],
        recorded_levels: levels,
        ..Default::default()
    };
    let mut prev = t[1];
    let k = TS_PER_LEVEL as usize;
    for l in 0..levels as usize {
        let b = 2 + k * l;
        let p = [t[b] - prev, t[b + 1] - t[b], t[b + 2] - t[b + 1], t[b + 3] - t[b + 2], t[b + 4] - t[b + 3]];
        prev = t[b + 4];
        times.phases.bin_ms += p[0];
        times.phases.split_ms += p[1];
        times.phases.classify_ms += p[2];
        times.phases.scan_ms += p[3];
        times.phases.scatter_ms += p[4];
        if (l as u32) <= depth {
            times.levels.push(p);
        }
    }
    times.phases.subtree_ms = times.total_ms - prev;
    let [c, e] = subtree_marks(levels).map(|i| t[i as usize]);
    times.phases.subtree_count_ms = c - prev;
    times.phases.subtree_place_ms = e - c;
    times
}
