//! Tests that need no GPU: the OBJ loader and its errors, the SAH cost function against a
//! hand-computed value, the tree checker (and that it catches broken trees), and the CPU traversal
//! twin against the f64 brute force.
mod common;
use common::*;
use glam::Vec3;
use kdtree_vk::gpu_types::{GpuRay, KdNode};
use kdtree_vk::kdtree::{self, check::check, cpu, sah, traverse, KdTree, SahCosts};
use kdtree_vk::render::{camera_rays, reference};
use kdtree_vk::scene::{self, parse_obj, Aabb, Camera, Mesh};

fn err_of(text: &str) -> String {
    match parse_obj("t.obj", text.as_bytes()).and_then(|m| m.validate().map(|_| m)) {
        Ok(_) => panic!("expected an error for {text:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn obj_bad_input_messages() {
    let cases: &[(&str, &str)] = &[
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "face index 4 is out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "face index -4 is out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "face index 0 is out of range"),
        ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 2 has a non-finite coordinate"),
        ("v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", "vertex 2 has a non-finite coordinate"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", "face with 2 vertices"),
        ("", "the file is empty"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "3 vertices but no triangles"),
        ("# just a comment\n", "the mesh is empty"),
        ("v 0 0 0\nv 1 x 0\n", "not a number"),
        ("hello world, this is not geometry\n", "the mesh is empty"),
    ];
    for (text, want) in cases {
        let e = err_of(text);
        assert!(e.contains(want), "for {text:?}: got '{e}', want '{want}'");
    }
    let e = parse_obj("b.obj", &[0x7f, b'E', b'L', b'F', 0, 1, 2, 3]).unwrap_err().to_string();
    assert!(e.contains("not an OBJ file (binary"), "{e}");
}

#[test]
fn file_errors_name_the_problem() {
    let dir = std::env::temp_dir().join(format!("kdtree-vk-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let e = scene::load(&dir.join("missing.obj")).unwrap_err().to_string();
    assert!(e.contains("cannot read") && e.contains("missing.obj"), "{e}");
    let e = scene::load(&dir).unwrap_err().to_string();
    assert!(e.contains("is a directory"), "{e}");
    // a truncated .obj.gz
    let gz = std::fs::read(scenes_dir().join("suzanne.obj.gz")).unwrap();
    let p = dir.join("trunc.obj.gz");
    std::fs::write(&p, &gz[..gz.len() / 2]).unwrap();
    let e = scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("truncated gzip"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cornell_box_parses() {
    // tabs after `v`, negative indices, quads, a missing .mtl
    let m = scene("CornellBox-Original.obj.gz");
    assert_eq!(m.triangle_count(), 34);
    let b = m.bounds();
    assert!((b.min.x + 1.02).abs() < 0.01 && (b.max.y - 1.99).abs() < 0.01, "{b:?}");
}

#[test]
fn default_scene_is_big_and_valid() {
    let m = scene::default_scene::mesh();
    m.validate().unwrap();
    assert!(m.triangle_count() >= 50_000, "{}", m.triangle_count());
}

/// Two unit squares' worth of triangles in a 2x1x1 box, split by hand.
#[test]
fn sah_cost_matches_hand_computation() {
    // triangle 0 in x in [0,1], triangle 1 in x in [1.5, 2]; both span y,z in [0,1]
    let mesh = Mesh {
        name: "tiny".into(),
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.5, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [1.5, 1.0, 1.0],
        ],
        indices: vec![[0, 1, 2], [3, 4, 5]],
    };
    let tree = KdTree {
        bounds: Some(Aabb { min: Vec3::ZERO, max: Vec3::new(2.0, 1.0, 1.0) }),
        nodes: vec![KdNode::interior(0, 1.25, 1), KdNode::leaf(0, 1), KdNode::leaf(1, 1)],
        refs: vec![0, 1],
        tri_count: 2,
        max_depth: 1,
    };
    check(&tree, &mesh).unwrap();
    // root area 2(2+1+2)=10; below cell 1.25x1x1: 2(1.25+1+1.25)=7; above 0.75x1x1: 2(0.75+1+0.75)=5
    let want = 1.0 * 1.0 + 80.0 * (7.0 / 10.0) + 80.0 * (5.0 / 10.0);
    let got = sah::tree_cost(&tree, &SahCosts::default());
    assert!((got - want).abs() < 1e-9, "got {got}, want {want}");
}

#[test]
fn checker_catches_broken_trees() {
    let mesh = scene("suzanne.obj.gz");
    let tree = cpu::build(&mesh, &Default::default());
    check(&tree, &mesh).unwrap();
    // empty the fullest leaf
    let mut t = tree.clone();
    let li = (0..t.nodes.len()).filter(|&i| t.nodes[i].is_leaf()).max_by_key(|&i| t.nodes[i].ref_count()).unwrap();
    let n = t.nodes[li];
    t.nodes[li] = KdNode::leaf(n.first_ref(), 0);
    let e = check(&t, &mesh).unwrap_err();
    assert!(e.contains("does not reference"), "{e}");
    // a stored reference no leaf holds (the subtree pass's dead root references once)
    let mut t = tree.clone();
    t.refs.push(0);
    let e = check(&t, &mesh).unwrap_err();
    assert!(e.contains("belong to no leaf"), "{e}");
    // a split outside its cell
    let mut t = tree.clone();
    let n = t.nodes[0];
    t.nodes[0] = KdNode::interior(n.axis(), 1e9, n.below_child());
    assert!(check(&t, &mesh).unwrap_err().contains("outside its cell"));
    // a cycle
    let mut t = tree.clone();
    let c = t.nodes[0].below_child();
    t.nodes[c as usize] = KdNode::interior(0, t.nodes[0].split(), 0);
    assert!(check(&t, &mesh).is_err());
}

#[test]
fn structure_check_catches_what_would_break_a_walk() {
    // the O(n) check every read-back GPU tree gets, and `check` starts with
    use kdtree_vk::kdtree::check::structure as check_structure;
    let mesh = scene("suzanne.obj.gz");
    let tree = cpu::build(&mesh, &Default::default());
    check_structure(&tree).unwrap();
    let c = tree.nodes[0].below_child();
    let mut t = tree.clone();
    t.nodes[c as usize] = KdNode::interior(0, 0.0, 0); // a child pointing back at the root
    assert!(check_structure(&t).unwrap_err().contains("has children 0"), "{:?}", check_structure(&t));
    let mut t = tree.clone();
    t.nodes[0] = KdNode::interior(0, 0.0, t.nodes.len() as u32 - 1); // children past the end
    assert!(check_structure(&t).is_err());
    let mut t = tree.clone();
    let li = (0..t.nodes.len()).find(|&i| t.nodes[i].is_leaf()).unwrap();
    t.nodes[li] = KdNode::leaf(t.refs.len() as u32 - 1, 2); // a range past the references
    assert!(check_structure(&t).unwrap_err().contains("references ["), "{:?}", check_structure(&t));
    let mut t = tree.clone();
    t.refs[0] = t.tri_count; // a triangle that does not exist
    assert!(check_structure(&t).unwrap_err().contains("references triangle"));
    assert!(check(&t, &mesh).unwrap_err().contains("references triangle"), "check must start with the structure check");
}

#[test]
fn cpu_trees_pass_the_checker() {
    for name in [
        "CornellBox-Original.obj.gz",
        "CornellBox-Sphere.obj.gz",
        "suzanne.obj.gz",
        "teapot.obj.gz",
        "sponza_dabrovic.obj.gz",
        "stanford-bunny.obj.gz",
    ] {
        let m = scene(name);
        let t = cpu::build(&m, &Default::default());
        let r = check(&t, &m).unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = t.stats();
        assert!(s.leaves > 1 && r.leaves_checked == s.leaves, "{name}: {s:?}");
        assert!(s.max_depth <= kdtree::default_max_depth(m.triangle_count()));
    }
    let m = scene::default_scene::mesh();
    let t = cpu::build(&m, &Default::default());
    check(&t, &m).unwrap();
}

#[test]
fn cpu_builder_beats_a_single_leaf() {
    let m = scene("teapot.obj.gz");
    let t = cpu::build(&m, &Default::default());
    let c = sah::tree_cost(&t, &SahCosts::default());
    let leaf_cost = 80.0 * m.triangle_count() as f64;
    assert!(c < leaf_cost / 50.0, "SAH {c} vs leaf {leaf_cost}");
}

fn cpu_trace_vs_reference(m: &Mesh, cam: &Camera, w: u32, h: u32) {
    let t = cpu::build(m, &Default::default());
    let (rays, _) = camera_rays(cam, w, h);
    let refh = reference::closest_hits(m, &rays, 64);
    let mut mismatches = 0;
    for (r, f) in rays.iter().zip(&refh) {
        let o = Vec3::from_slice(&r.org_tmin[..3]);
        let d = Vec3::from_slice(&r.dir_tmax[..3]);
        let g = traverse::trace(&t, m, o, d, r.org_tmin[3], r.dir_tmax[3], false);
        let ok = match (g, f) {
            (traverse::TraceResult::Hit { t, .. }, Some(f)) => ((t as f64 - f.t).abs() / f.t) <= 1e-4,
            (traverse::TraceResult::Miss, None) => true,
            _ => false,
        };
        mismatches += (!ok) as u32;
    }
    assert_eq!(mismatches, 0, "{}: CPU traversal disagrees with the reference", m.name);
    assert!(refh.iter().filter(|h| h.is_some()).count() > rays.len() / 10, "camera sees too little of {}", m.name);
}

#[test]
fn cpu_traversal_matches_brute_force() {
    for name in ["CornellBox-Original.obj.gz", "suzanne.obj.gz", "teapot.obj.gz"] {
        let m = scene(name);
        let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
        cpu_trace_vs_reference(&m, &cam, 128, 128);
    }
}

#[test]
fn reference_cull_is_exact() {
    // the culled reference equals the plain brute force (group size 1 never culls)
    let m = scene("teapot.obj.gz");
    let cam = Camera::frame(&m.bounds(), 45.0, 1.0);
    let (rays, _) = camera_rays(&cam, 64, 64);
    let a = reference::closest_hits(&m, &rays, 64);
    let b = reference::closest_hits(&m, &rays, 1);
    assert_eq!(a, b);
    assert!(a.iter().filter(|h| h.is_some()).count() > 500);
    // and random rays, 64 per random origin (inside and outside the mesh bounds)
    let mut s = 12345u64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let bb = m.bounds();
    let mut o = Vec3::ZERO;
    let rays: Vec<GpuRay> = (0..64 * 32)
        .map(|i| {
            if i % 64 == 0 {
                o = bb.min + (bb.max - bb.min) * Vec3::new(rnd() * 3.0 - 1.0, rnd() * 3.0 - 1.0, rnd() * 3.0 - 1.0);
            }
            let d = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            GpuRay { org_tmin: o.extend(0.0).into(), dir_tmax: d.extend(f32::MAX).into() }
        })
        .collect();
    let a = reference::closest_hits(&m, &rays, 64);
    let b = reference::closest_hits(&m, &rays, 1);
    assert_eq!(a, b);
    assert!(a.iter().filter(|h| h.is_some()).count() > 50);
}

#[test]
fn the_subtree_pass_runs_for_every_scene_unless_a_knob_says_otherwise() {
    use kdtree_vk::bench::parse_config;
    use kdtree_vk::kernels::build::expert::{Plan, SubtreePass, Tuning};
    let plan = |c: &str| {
        let c = parse_config(c).unwrap();
        let e = c.expert_over(Tuning::default());
        Plan::new(&c.build, &e.tuning, &e.ablations)
    };
    assert_eq!(Tuning::default().subtrees, SubtreePass::Always, "the H100 row runs it for every scene");
    // the presets keep it, and `subtree` asks for it
    for c in ["fast", "balanced", "high", "balanced,subtree", "balanced,no-subtree,subtree"] {
        assert!(plan(c).subtree_pass(), "{c}: on");
    }
    for off in ["balanced,no-subtree", "fast,no-small-path", "balanced,subtree,no-subtree"] {
        assert!(!plan(off).subtree_pass(), "{off}: off");
    }
    // every ablation parses by its name, and an unknown knob's error lists them all
    for a in kdtree_vk::kernels::build::expert::Ablation::ALL {
        parse_config(&format!("balanced,{}", a.name())).unwrap();
    }
    let e = parse_config("balanced,bins=32").unwrap_err();
    assert!(e.contains("no-small-path") && e.contains("no-any-hit") && e.contains("wg="), "{e}");
}

#[test]
fn the_depth_knob_sets_the_depth_cap_and_refuses_what_the_builder_cannot_record() {
    use kdtree_vk::bench::parse_config;
    use kdtree_vk::kdtree::MAX_DEPTH_LIMIT;
    let c = parse_config("balanced,depth=3").unwrap();
    assert_eq!(c.build.max_depth, Some(3));
    assert_eq!(parse_config("balanced").unwrap().build.max_depth, None, "without the knob: pbrt's cap");
    assert_eq!(parse_config(&format!("fast,depth={MAX_DEPTH_LIMIT}")).unwrap().build.max_depth, Some(MAX_DEPTH_LIMIT));
    // the cap it sets binds a build: a tree of depth 3 at most (suzanne's is ~21 uncapped)
    let m = scene("suzanne.obj.gz");
    let p = cpu::CpuBuildParams { max_depth: c.build.max_depth, ..Default::default() };
    let t = cpu::build(&m, &p);
    check(&t, &m).unwrap();
    assert_eq!(t.stats().max_depth, 3);
    for bad in
        ["balanced,depth=0", "balanced,depth=-1", "balanced,depth=x", &format!("high,depth={}", MAX_DEPTH_LIMIT + 1)]
    {
        let e = parse_config(bad).unwrap_err();
        assert!(e.contains("depth must be"), "{bad}: {e}");
    }
    assert!(parse_config("balanced,bins=32").unwrap_err().contains("depth=N"));
}

#[test]
fn the_bonus_knob_sets_the_empty_side_bonus_which_the_presets_leave_out() {
    use kdtree_vk::bench::parse_config;
    assert_eq!(parse_config("balanced").unwrap().build.costs.empty_bonus, 0.0, "the presets: no bonus");
    let c = parse_config("fast,bonus=0.5").unwrap();
    assert_eq!(c.build.costs.empty_bonus, 0.5);
    for bad in ["balanced,bonus=1", "balanced,bonus=-0.1", "balanced,bonus=x"] {
        let e = parse_config(bad).unwrap_err();
        assert!(e.contains("bonus must be"), "{bad}: {e}");
    }
    // it changes the tree: pbrt's bonus cuts off empty space the SAH alone leaves in
    let m = scene("suzanne.obj.gz");
    let with = cpu::build(&m, &cpu::CpuBuildParams { costs: c.build.costs, ..Default::default() });
    let without = cpu::build(&m, &Default::default());
    check(&with, &m).unwrap();
    check(&without, &m).unwrap();
    assert_ne!(with.nodes.len(), without.nodes.len());
}

#[test]
fn the_plot_legend_lies_outside_every_panel() {
    use kdtree_vk::bench::{plot, BenchRow};
    // 10 scenes x 6 configurations (4 builder configurations and the driver's two anchors)
    let configs = ["cpu_reference", "balanced", "fast", "high", "vk_as_fast_build", "vk_as_fast_trace"];
    let mut rows = Vec::new();
    for s in 0..10 {
        for (k, c) in configs.iter().enumerate() {
            let anchor = c.starts_with("vk_as_");
            rows.push(BenchRow {
                scene: format!("scene{s}.obj.gz"),
                config: c.to_string(),
                triangles: 1000 * (s + 1),
                time_to_image_ms: 1.0 + k as f64 + s as f64 * 0.1,
                sah_ratio: if anchor { f64::NAN } else { 1.0 + 0.01 * k as f64 },
                image_rmse: (!anchor).then_some(0.001 * k as f64),
                ..Default::default()
            });
        }
    }
    let lay = plot::layout(&rows);
    assert_eq!(lay.panels.len(), 10);
    let (lx0, ly0, lx1, ly1) = lay.legend;
    assert!(lx1 <= lay.size.0 && ly1 <= lay.size.1, "the legend is inside the figure: {lay:?}");
    for &(x0, y0, x1, y1) in &lay.panels {
        let overlap = x0 < lx1 && lx0 < x1 && y0 < ly1 && ly0 < y1;
        assert!(!overlap, "the legend {:?} covers the panel {:?}", lay.legend, (x0, y0, x1, y1));
    }
    // every configuration has a legend slot in the strip
    let rows_of_entries = (configs.len() as u32).div_ceil(lay.per_row);
    assert!(ly1 - ly0 >= rows_of_entries * 22, "{lay:?}");
    let out = std::env::temp_dir().join(format!("kdtree-plot-{}.png", std::process::id()));
    plot::plot(&rows, &out).unwrap();
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), lay.size);
    std::fs::remove_file(&out).ok();
}

#[test]
fn zero_area_rule_is_exact_over_the_whole_f32_range() {
    use rand::SeedableRng;
    let mut rng = rand::rngs::StdRng::seed_from_u64(16);
    let (m, truth) = shapes::collinearity_cases(&mut rng, 20_000);
    let wrong: Vec<usize> = (0..truth.len()).filter(|&i| m.is_degenerate(i) != truth[i]).collect();
    assert!(wrong.is_empty(), "{} wrong, first {:?}", wrong.len(), &wrong[..wrong.len().min(10)]);
    let collinear = truth.iter().filter(|&&c| c).count();
    assert!(collinear > 10_000 && collinear < 18_000, "{collinear} collinear of {}", truth.len());
    // the cases reach denormals and the top of the range
    let mags: Vec<f32> = m.positions.iter().flatten().map(|x| x.abs()).filter(|&x| x > 0.0).collect();
    assert!(mags.iter().any(|&x| x < f32::MIN_POSITIVE) && mags.iter().any(|&x| x > 1e30));
}

#[test]
fn the_exact_zero_area_rule_drops_what_the_f64_rule_dropped_on_every_shared_scene() {
    // the f64 rule of earlier versions (the edges' cross product in f64 exactly zero) and the exact
    // rule agree on every real scene, so the builders' trees are the same node for node
    let dir = scenes_dir();
    let mut names: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).map(|e| e.path()).collect();
    names.retain(|p| p.to_string_lossy().ends_with(".obj.gz"));
    names.sort();
    assert!(names.len() >= 8, "{} scenes in {}", names.len(), dir.display());
    for p in names {
        let m = scene::load(&p).unwrap();
        let mut dropped = 0;
        for i in 0..m.triangle_count() {
            let [a, b, c] = m.tri_f64(i);
            let f64_rule = (b - a).cross(c - a) == glam::DVec3::ZERO;
            assert_eq!(m.is_degenerate(i), f64_rule, "{}: triangle {i}", p.display());
            dropped += f64_rule as usize;
        }
        eprintln!("{}: {dropped} zero-area triangles of {}", p.display(), m.triangle_count());
    }
}
