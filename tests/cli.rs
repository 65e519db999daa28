//! The command line as a user meets it: JSON keys other tools read, exit codes, `error: ...` messages,
//! and the output file never clobbered by a failed run.
mod common;
use common::*;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kdtree-vk"))
}

fn has_gpu() -> bool {
    gpu().is_some()
}

fn run(args: &[&str]) -> (i32, String, String) {
    let o = bin().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn verify_json_has_stable_keys_and_zero_mismatches() {
    if !has_gpu() {
        return;
    }
    let p = scenes_dir().join("teapot.obj.gz");
    let (code, out, err) = run(&["verify", p.to_str().unwrap(), "--json", "--width", "64", "--height", "48"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for k in ["scene", "device", "builder", "width", "height", "rays", "hits", "mismatches", "max_rel_t_error"] {
        assert!(v.get(k).is_some(), "missing key {k} in {out}");
    }
    assert_eq!(v["rays"], 64 * 48);
    assert_eq!(v["mismatches"], 0);
    assert!(v["hits"].as_u64().unwrap() > 300);
}

#[test]
fn verify_of_a_thousand_instances_of_ten_meshes_has_zero_mismatches() {
    if !has_gpu() {
        return;
    }
    let (code, out, err) = run(&["verify", "instances:1000:10", "--json", "--width", "96", "--height", "96"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!((v["instances"].as_u64(), v["meshes"].as_u64()), (Some(1000), Some(10)));
    assert_eq!(v["rays"], 96 * 96);
    assert_eq!(v["mismatches"], 0, "{out}");
    assert!(v["hits"].as_u64().unwrap() > 96 * 96 / 5, "{out}");
    assert!(v["top_build_ms"].as_f64().unwrap() > 0.0);
    // a bad scene name is an error naming it, not a panic
    let (code, _, err) = run(&["verify", "instances:0"]);
    assert_ne!(code, 0);
    assert!(err.contains("instances:N[:M] needs"), "{err}");
}

#[test]
fn bench_of_instances_of_the_shared_meshes_times_the_top_level_and_checks_the_sample() {
    if !has_gpu() {
        return;
    }
    let d = scenes_dir();
    let f = |n: &str| d.join(n).to_str().unwrap().to_string();
    // the teapot named twice: picked twice as often as the monkey
    let spec = format!("instances:150:{},{},{}", f("teapot.obj.gz"), f("suzanne.obj.gz"), f("teapot.obj.gz"));
    let dir = std::env::temp_dir().join(format!("kdtree-bench-inst-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("rows.json");
    let (code, _, err) = run(&[
        "bench",
        &spec,
        "--no-cpu",
        "--width",
        "96",
        "--height",
        "64",
        "--repeat",
        "2",
        "--warmup",
        "1",
        "--verify-size",
        "32",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let rows: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let ours = rows.as_array().unwrap().iter().find(|r| r["config"] == "balanced").expect("the kd-tree row");
    assert_eq!(ours["scene"], "instances:150:teapot.obj.gz,suzanne.obj.gz,teapot.obj.gz");
    assert_eq!(ours["instances"], 150);
    assert_eq!(ours["triangles"], 6320 + 968, "each mesh once: {ours}");
    let inst = ours["instanced_triangles"].as_u64().unwrap();
    // every instance is one of the two meshes, and both are used
    assert!(inst > 150 * 968 && inst < 150 * 6320, "{ours}");
    assert_eq!((ours["mismatches"].as_u64(), ours["shadow_mismatches"].as_u64()), (Some(0), Some(0)), "{ours}");
    assert!(ours["rays_checked"].as_u64().unwrap() >= 32 * 32, "{ours}");
    for k in ["mesh_build_ms", "build_ms_median", "trace_primary_ms", "trace_shadow_ms", "primary_mrays_s"] {
        assert!(ours[k].as_f64().is_some_and(|x| x > 0.0), "{k} in {ours}");
    }
    // an unreadable mesh file is named
    let (code, _, err) = run(&["bench", "instances:10:/nonexistent/mesh.obj", "--no-cpu"]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/mesh.obj"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn animate_moves_instances_and_reports_the_top_level_apart() {
    if !has_gpu() {
        return;
    }
    let (code, out, err) =
        run(&["animate", "instances:120:4", "--frames", "3", "--width", "64", "--height", "48", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!((v["frames"].as_u64(), v["instances"].as_u64()), (Some(3), Some(120)));
    for k in ["mesh_build_ms", "top_build_ms_median", "trace_ms_median"] {
        assert!(v[k].as_f64().is_some_and(|x| x > 0.0), "{k} in {out}");
    }
}

#[test]
fn animate_takes_a_build_configuration() {
    // `animate --config`: the engine path's builds with a bench configuration's knobs. With no
    // spare levels (`margin=0`) the teapot's tree, which the twist deepens by a level within its
    // first 12 frames, pauses and continues on such a frame; with the default margin it does
    // not (the same trees: only the levels recorded differ)
    if !has_gpu() {
        return;
    }
    let p = scenes_dir().join("teapot.obj.gz");
    let anim = |c: &str| {
        let (code, out, err) = run(&[
            "animate",
            p.to_str().unwrap(),
            "--frames",
            "12",
            "--width",
            "64",
            "--height",
            "48",
            "--json",
            "--config",
            c,
        ]);
        assert_eq!(code, 0, "{c}: {err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["config"], c);
        v["continued_frames"].as_u64().unwrap()
    };
    assert_eq!(anim("balanced"), 0);
    assert!(anim("balanced,margin=0") > 0, "margin=0: no frame continued");
    for (c, want) in [("balanced,trace=ff", "builder's knobs only"), ("balanced,bogus", "unknown knob 'bogus'")] {
        let (code, _, err) = run(&["animate", p.to_str().unwrap(), "--frames", "1", "--config", c]);
        assert!(code != 0 && err.contains(want), "{c}: {code} {err}");
    }
}

#[test]
fn render_of_the_cornell_box_shows_its_mtl_colours() {
    if !has_gpu() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("kdtree-cli-kd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("cornell.png");
    let p = scenes_dir().join("CornellBox-Original.obj.gz");
    let (code, stdout, err) =
        run(&["render", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--width", "96", "--height", "96"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("base colours"), "{stdout}");
    let img = image::open(&out).unwrap().to_rgb8();
    let tint = |p: &image::Rgb<u8>, c: usize| {
        let (v, o1, o2) = (p[c] as u32, p[(c + 1) % 3] as u32, p[(c + 2) % 3] as u32);
        v > 40 && 2 * v > 3 * o1 && 2 * v > 3 * o2
    };
    let red = img.pixels().filter(|p| tint(p, 0)).count();
    let green = img.pixels().filter(|p| tint(p, 1)).count();
    assert!(red > 200 && green > 100, "red wall {red} px, green wall {green} px");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn stats_json_has_stable_keys() {
    if !has_gpu() {
        return;
    }
    let p = scenes_dir().join("suzanne.obj.gz");
    let (code, out, err) = run(&["stats", p.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for k in
        ["scene", "device", "builder", "triangles", "nodes", "leaves", "max_depth", "leaf_refs", "sah_cost", "build_ms"]
    {
        assert!(v.get(k).is_some(), "missing key {k} in {out}");
    }
    assert_eq!(v["triangles"], 968);
    assert!(v["sah_cost"].as_f64().unwrap() > 0.0);
    // a builder configuration as bench takes it: without the subtree pass (shipped for every
    // scene), the same tree, no subtree roots counted
    let (code, out2, err) = run(&["stats", p.to_str().unwrap(), "--json", "--config", "balanced,no-subtree"]);
    assert_eq!(code, 0, "{err}");
    let w: serde_json::Value = serde_json::from_str(out2.trim()).unwrap();
    assert_eq!(w["sah_cost"], v["sah_cost"]);
    let roots = |x: &serde_json::Value| {
        x["level_stats"].as_array().unwrap().iter().map(|l| l[6].as_u64().unwrap()).sum::<u64>()
    };
    assert!(roots(&v) > 0, "{out}");
    assert_eq!(roots(&w), 0, "{out2}");
    let (code, _, err) = run(&["stats", p.to_str().unwrap(), "--config", "balanced,bogus"]);
    assert_ne!(code, 0);
    assert!(err.contains("unknown knob 'bogus'"), "{err}");
}

#[test]
fn stats_rebuild_times_a_rebuild_of_the_same_tree() {
    // `--rebuild`: the reported build starts from the capacities the previous tree was fitted to
    // (its levels and the margin), as bench's timed builds do, where a plain `stats` build records
    // the levels a fresh build guesses
    if !has_gpu() {
        return;
    }
    let p = scenes_dir().join("suzanne.obj.gz");
    let p = p.to_str().unwrap();
    let stats = |extra: &[&str]| {
        let (code, out, err) = run(&[&["stats", p, "--json"], extra].concat());
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(out.trim()).unwrap()
    };
    let (fresh, re) = (stats(&[]), stats(&["--rebuild"]));
    assert_eq!(fresh["digest"], re["digest"], "the rebuild built another tree");
    let recorded = |v: &serde_json::Value| v["phases_ms"]["recorded_levels"].as_u64().unwrap();
    let used = re["level_stats"].as_array().unwrap().iter().filter(|l| l[0].as_u64().unwrap() > 0).count() as u64;
    assert!(recorded(&re) < recorded(&fresh), "rebuild {} levels, fresh {}", recorded(&re), recorded(&fresh));
    // (the levels the tree used, and the rebuilds' margin)
    let margin = kdtree_vk::kernels::build::LEVEL_MARGIN as u64;
    assert_eq!(recorded(&re), used + margin, "{re}");
    // (timed: the build's GPU timestamps, and the times of each level the tree used)
    assert!(re["build_ms"].as_f64().unwrap() > 0.0, "{re}");
    assert_eq!(re["phases_ms"]["levels"].as_array().unwrap().len() as u64, used, "{re}");
    // (the CPU builder has nothing to rebuild from: a plain build)
    let cpu = stats(&["--builder", "cpu", "--rebuild"]);
    assert_eq!(cpu["builder"], "cpu", "{cpu}");
}

#[test]
fn the_subtree_stage_clock_builds_the_same_tree_and_counts_every_stage() {
    // `st-clock` (a measurement): the counting pass stamps its stages with the SM's cycle counter;
    // the same tree (digest), the stages in order, one count a subtree root; `stats` opens the
    // device with VK_KHR_shader_clock for it, `bench` (whose device is opened without) refuses it
    // clearly
    if !has_gpu() {
        return;
    }
    let b = scenes_dir().join("CornellBox-Original.obj.gz");
    let b = b.to_str().unwrap();
    let (code, _, err) =
        run(&["bench", b, "--no-cpu", "--no-anchors", "--repeat", "1", "--config", "balanced,st-clock"]);
    assert_ne!(code, 0);
    assert!(err.contains("st-clock needs VK_KHR_shader_clock"), "{err}");
    let p = scenes_dir().join("teapot.obj.gz");
    let p = p.to_str().unwrap();
    let o = bin().args(["stats", p, "--json", "--config", "balanced,st-clock"]).output().unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    if err.contains("needs VK_KHR_shader_clock") {
        eprintln!("skipping: the device offers no VK_KHR_shader_clock");
        return;
    }
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let (code, plain, err) = run(&["stats", p, "--json"]);
    assert_eq!(code, 0, "{err}");
    let w: serde_json::Value = serde_json::from_str(plain.trim()).unwrap();
    assert_eq!(v["digest"], w["digest"], "st-clock changed the tree");
    let c: Vec<u64> = v["subtree_clock"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
    let roots: u64 = v["level_stats"].as_array().unwrap().iter().map(|l| l[6].as_u64().unwrap()).sum();
    assert_eq!(c[6], roots, "one count a subtree root: {c:?}");
    assert!(c[0] > 0 && c[0] <= c[1] && c[1] <= c[2] && c[2] <= c[3], "stages out of order: {c:?}");
    assert!(c[4] >= c[7] && c[7] > 0 && c[5] > 0, "{c:?}");
    // (a frontier level's four steps, each summed over the levels of some workgroup)
    assert!(c[8..12].iter().all(|&x| x > 0) && c[8..12].iter().sum::<u64>() <= c[2] * 4, "{c:?}");
    assert!(w["subtree_clock"].as_array().unwrap().iter().all(|x| x == 0), "{plain}");
}

#[test]
fn render_writes_a_png() {
    if !has_gpu() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("kdtree-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("teapot.png");
    let p = scenes_dir().join("teapot.obj.gz");
    let (code, stdout, err) =
        run(&["render", p.to_str().unwrap(), "--out", out.to_str().unwrap(), "--width", "96", "--height", "64"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("Mrays/s"), "{stdout}");
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (96, 64));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn errors_are_clear_and_nonzero() {
    let (code, _, err) = run(&["stats", "/nonexistent/scene.obj"]);
    assert_ne!(code, 0);
    assert!(err.starts_with("error: ") && err.contains("cannot read /nonexistent/scene.obj"), "{err}");
    // the argument parser rejects bad numbers
    let (code, _, err) = run(&["render", "default", "--width", "0"]);
    assert_ne!(code, 0);
    assert!(err.contains("--width"), "{err}");
    let (code, _, err) = run(&["render", "default", "--fov", "-5"]);
    assert_ne!(code, 0);
    assert!(err.contains("field of view"), "{err}");
    // an unwritable --out fails before any work and leaves nothing behind
    let (code, _, err) = run(&["render", "default", "--out", "/nonexistent-dir/x.png"]);
    assert_ne!(code, 0);
    assert!(err.contains("does not exist"), "{err}");
    let (code, _, err) = run(&["render", "default", "--eye", "1,2,3", "--target", "1,2,3"]);
    assert_ne!(code, 0);
    assert!(err.contains("eye and target are the same point"), "{err}");
}

#[test]
fn bench_trace_f64_needs_the_feature_and_then_matches_the_brute_force() {
    // the f64 ablation (issue 16's old arithmetic) runs only on a device created with shaderFloat64,
    // which KDTREE_F64=1 asks for (an H100 or H200 has it without: its shipped trace is the f64
    // one): with KDTREE_NO_F64=1, on every device, a clear error; with KDTREE_F64=1 (lavapipe
    // offers the feature), the sampled rays of every kind match the f64 brute force
    if !has_gpu() {
        return;
    }
    let p = scenes_dir().join("suzanne.obj.gz");
    let args = |j: &str| {
        let mut a: Vec<String> = ["bench", p.to_str().unwrap(), "--no-cpu", "--no-anchors", "--repeat", "1"]
            .into_iter()
            .map(String::from)
            .collect();
        a.extend(["--warmup", "0", "--width", "96", "--height", "64", "--verify-size", "32"].map(String::from));
        a.extend(["--config", "balanced,trace=f64", "--json", j].map(String::from));
        a
    };
    let dir = std::env::temp_dir().join(format!("kdtree-f64-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let j = dir.join("f.json");
    let o = bin().args(args(j.to_str().unwrap())).env_remove("KDTREE_F64").env("KDTREE_NO_F64", "1").output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0));
    assert!(err.contains("shaderFloat64") && err.contains("KDTREE_F64=1"), "{err}");
    let o = bin().args(args(j.to_str().unwrap())).env("KDTREE_F64", "1").env_remove("KDTREE_NO_F64").output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if o.status.code() != Some(0) && err.contains("needs a device created with shaderFloat64") {
        eprintln!("skipped: the device does not offer shaderFloat64");
        return;
    }
    assert_eq!(o.status.code(), Some(0), "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    assert_eq!(rows.len(), 1);
    let r = &rows[0];
    assert_eq!(r["config"], "balanced,trace=f64");
    assert_eq!(r["rays_checked"], 1024);
    for k in ["mismatches", "shadow_mismatches", "diffuse_mismatches"] {
        assert_eq!(r[k], 0, "{k}: {r}");
    }
    assert!(r["trace_primary_ms"].as_f64().unwrap() > 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_smoke_rows_are_complete() {
    if !has_gpu() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("kdtree-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let j = dir.join("b.json");
    let c = dir.join("b.csv");
    let png = dir.join("b.png");
    let p = scenes_dir().join("CornellBox-Sphere.obj.gz");
    let (code, out, err) = run(&[
        "bench",
        p.to_str().unwrap(),
        "--repeat",
        "1",
        "--warmup",
        "0",
        "--width",
        "64",
        "--height",
        "48",
        "--verify-size",
        "32",
        "--config",
        "balanced",
        "--config",
        "fast",
        "--config",
        "balanced,subtree",
        "--json",
        j.to_str().unwrap(),
        "--csv",
        c.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("| CornellBox-Sphere.obj.gz | balanced |"), "{out}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(&j).unwrap()).unwrap();
    let configs: Vec<&str> = rows.iter().map(|r| r["config"].as_str().unwrap()).collect();
    assert!(configs.starts_with(&["cpu_reference", "balanced", "fast", "balanced,subtree"]), "{configs:?}");
    let keys = [
        "scene",
        "config",
        "device",
        "triangles",
        "build_ms_median",
        "build_ms_min",
        "build_ms_max",
        "trace_primary_ms",
        "primary_mrays_s",
        "trace_shadow_ms",
        "shadow_mrays_s",
        "trace_diffuse_ms",
        "diffuse_mrays_s",
        "sah_cost",
        "sah_ratio",
        "mismatches",
        "shadow_mismatches",
        "diffuse_mismatches",
        "rays_checked",
        "max_rel_t_error",
        "image_rmse",
        "gpu_memory_bytes",
        "tree_bytes",
        "build_retries",
        "time_to_image_ms",
        // the per-phase split of the build
        "bounds_ms",
        "bin_ms",
        "split_ms",
        "classify_ms",
        "scan_ms",
        "scatter_ms",
        "subtree_ms",
        "subtree_count_ms",
        "subtree_place_ms",
        "clock_ratio",
    ];
    for r in &rows {
        for k in keys {
            assert!(r.get(k).is_some(), "row {} lacks {k}", r["config"]);
        }
        // no clock warm-up on a CPU device (its clocks are the host's), so no probe; on a GPU
        // every row but the CPU reference's has one, at or above the fastest it ran
        let cpu_device = r["device"].as_str().unwrap().contains("llvmpipe");
        match r["clock_ratio"].as_f64() {
            None => assert!(cpu_device || r["config"] == "cpu_reference", "{}: no clock_ratio", r["config"]),
            Some(x) => assert!(!cpu_device && x >= 1.0 && x.is_finite(), "{}: clock_ratio {x}", r["config"]),
        }
        // the driver's BVH (a device with ray tracing pipelines; none on lavapipe): its build, its
        // size and its traces of the same rays (its own hit rule: its mismatches are reported,
        // not ours to bound; no phases, no image)
        if r["config"].as_str().unwrap().starts_with("vk_as_") {
            assert!(!cpu_device, "{r}");
            for k in ["build_ms_median", "trace_primary_ms", "trace_shadow_ms", "trace_diffuse_ms"] {
                assert!(r[k].as_f64().unwrap() > 0.0, "{k}: {r}");
            }
            assert!(r["tree_bytes"].as_u64().unwrap() > 0 && r["rays_checked"] == 32 * 32, "{r}");
            continue;
        }
        // the subtree pass's counting pass and placement are parts of it (lavapipe's row
        // timestamps every pass)
        let ms = |k: &str| r[k].as_f64().unwrap_or(-1.0);
        if r["config"] != "cpu_reference" {
            let (count, place, all) = (ms("subtree_count_ms"), ms("subtree_place_ms"), ms("subtree_ms"));
            assert!(count > 0.0 && place > 0.0 && count + place <= all, "{}: {count} + {place} of {all}", r["config"]);
        }
        // every kind of ray of the workload's sample against the f64 brute force
        for k in ["mismatches", "shadow_mismatches", "diffuse_mismatches"] {
            assert_eq!(r[k], 0, "{k}: {r}");
        }
        assert_eq!(r["rays_checked"], 32 * 32);
        // the finished tree is part of what the GPU build allocated (the CPU's allocates none)
        let (tree, peak) = (r["tree_bytes"].as_u64().unwrap(), r["gpu_memory_bytes"].as_u64().unwrap());
        let gpu = r["config"] != "cpu_reference";
        assert!(tree > 48 && (tree < peak) == gpu && (peak > 0) == gpu, "tree {tree} bytes, build peak {peak}: {r}");
        for k in ["trace_shadow_ms", "trace_diffuse_ms", "shadow_mrays_s", "diffuse_mrays_s"] {
            assert!(r[k].as_f64().unwrap() > 0.0, "{k}: {r}");
        }
        // the rendered subset against the brute-force image (a few shadow-edge pixels may differ)
        let rmse = r["image_rmse"].as_f64().unwrap();
        assert!((0.0..0.02).contains(&rmse), "image RMSE {rmse}");
        assert!(r["build_ms_median"].as_f64().unwrap() > 0.0 && r["trace_primary_ms"].as_f64().unwrap() > 0.0);
    }
    // the subtree pass builds the same tree: the same SAH cost
    let sah = |cfg: &str| rows.iter().find(|r| r["config"] == cfg).unwrap()["sah_cost"].as_f64().unwrap();
    assert_eq!(sah("balanced"), sah("balanced,subtree"));
    assert_eq!(std::fs::read_to_string(&c).unwrap().lines().count(), rows.len() + 1);
    let plot = image::open(&png).unwrap();
    assert!(plot.width() >= 600 && plot.height() >= 500, "{}x{}", plot.width(), plot.height());
    // the same plot again from the JSON, no device involved
    let png2 = dir.join("b2.png");
    let (code, out, err) = run(&["plot", j.to_str().unwrap(), "--out", png2.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(&format!("({} rows)", rows.len())), "{out}");
    assert_eq!(image::open(&png2).unwrap().width(), plot.width());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn devices_lists_every_device_with_its_unmet_requirements() {
    if !has_gpu() {
        return;
    }
    let (code, out, err) = run(&["devices", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let list = v.as_array().expect("a list");
    assert!(!list.is_empty());
    for d in list {
        for k in ["index", "name", "kind", "api_version", "usable", "unmet"] {
            assert!(d.get(k).is_some(), "missing key {k} in {d}");
        }
        // usable exactly when nothing is unmet
        assert_eq!(d["usable"].as_bool().unwrap(), d["unmet"].as_array().unwrap().is_empty(), "{d}");
    }
    // the device the tests run on is usable
    assert!(list.iter().any(|d| d["usable"] == true));
    let (code, text, _) = run(&["devices"]);
    assert_eq!(code, 0);
    assert!(text.contains("usable"), "{text}");
}

#[test]
fn kernel_stats_reports_the_compilers_statistics_or_says_the_device_has_none() {
    if !has_gpu() {
        return;
    }
    let (code, out, err) = run(&["kernel-stats"]);
    if code == 0 {
        // a device with VK_KHR_pipeline_executable_properties: a line per trace kernel
        for k in ["trace:", "trace_leaf:", "trace_count:"] {
            assert!(out.lines().any(|l| l.starts_with(k)), "{out}");
        }
    } else {
        // (lavapipe): a clear error, not a panic
        assert!(err.contains("VK_KHR_pipeline_executable_properties"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // the build kernels of a configuration (`--config`, as `bench`'s): an unknown knob is named
    let (code, _, err) = run(&["kernel-stats", "--config", "balanced,no-such-knob"]);
    assert_ne!(code, 0);
    assert!(err.contains("unknown knob 'no-such-knob'") && !err.contains("panicked"), "{err}");
}
