//! Each GPU builder pass against its CPU twin, on random inputs, including sizes that are not
//! multiples of the workgroup size and sizes above one dispatch's group limit.
mod common;
use common::*;
use kdtree_vk::kernels::build::passes;
use kdtree_vk::scene::Mesh;
use rand::{Rng, SeedableRng};

fn random_mesh(rng: &mut impl Rng, n: usize) -> Mesh {
    let mut m = Mesh { name: "random".into(), ..Default::default() };
    for i in 0..n {
        let c = [rng.gen_range(-10.0..10.0f32), rng.gen_range(-10.0..10.0f32), rng.gen_range(-10.0..10.0f32)];
        for _ in 0..3 {
            m.positions.push([c[0] + rng.gen_range(-1.0..1.0f32), c[1] + rng.gen_range(-1.0..1.0f32), c[2] + rng.gen_range(-1.0..1.0f32)]);
        }
        let b = 3 * i as u32;
        m.indices.push([b, b + 1, b + 2]);
    }
    // some degenerate ones: repeated vertex, collinear
    if n > 10 {
        m.indices[3] = [0, 0, 1];
        let b = m.positions.len() as u32;
        m.positions.extend([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]);
        m.indices[7] = [b, b + 1, b + 2];
    }
    m
}

#[test]
fn prep_matches_cpu() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    for n in [1usize, 255, 257, 300, 511, 600, 1000, 5000] {
        let m = random_mesh(&mut rng, n);
        let (bounds, valid, rmin, rmax, ov) = passes::prep(&g.ctx, g.kernels.build(), &m).unwrap();
        assert_eq!(ov, 0);
        let unwritten: Vec<usize> = (0..n).filter(|&i| bounds[i][0][0].to_bits() == 0xDEADBEEF).collect();
        assert!(unwritten.is_empty(), "n={n}: {} unwritten, first {:?}", unwritten.len(), &unwritten[..unwritten.len().min(20)]);
        let mut root = kdtree_vk::scene::Aabb::EMPTY;
        for i in 0..n {
            let b = m.tri_bounds(i);
            assert_eq!(&bounds[i][0][..3], &b.min.to_array()[..], "tri {i}");
            assert_eq!(&bounds[i][1][..3], &b.max.to_array()[..], "tri {i}");
            let deg = m.is_degenerate(i);
            assert_eq!(valid[i], (!deg) as u32, "tri {i} degenerate {deg}");
            if !deg {
                root = root.union(&b);
            }
        }
        assert_eq!(rmin, root.min.to_array());
        assert_eq!(rmax, root.max.to_array());
    }
}

#[test]
fn scans_match_cpu() {
    let Some(g) = gpu() else { return };
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    for n in [1usize, 7, 1023, 1024, 1025, 70_000, 300_001] {
        let data: Vec<[u32; 2]> = (0..n).map(|_| [rng.gen_range(0..3), rng.gen_range(0..100)]).collect();
        let got = passes::scan2(&g.ctx, g.kernels.build(), &data).unwrap();
        let mut acc = [0u32; 2];
        for i in 0..=n {
            assert_eq!(got[i], acc, "scan2 n={n} i={i}");
            if i < n {
                acc[0] += data[i][0];
                acc[1] += data[i][1];
            }
        }
        let data: Vec<[u32; 4]> = (0..n).map(|_| [rng.gen_range(0..3), rng.gen_range(0..100), 1, rng.gen_range(0..5)]).collect();
        let got = passes::scan4(&g.ctx, g.kernels.build(), &data).unwrap();
        let mut acc = [0u32; 4];
        for i in 0..=n {
            assert_eq!(got[i], acc, "scan4 n={n} i={i}");
            if i < n {
                for c in 0..4 {
                    acc[c] += data[i][c];
                }
            }
        }
    }
}
