//! `tuvcast rays --any | --count | --list` end to end: the files and their layouts
//! (docs/rays.md), on a closed icosphere with rays whose answers are known exactly (a ray
//! through the centre crosses the sphere twice; one beside it misses; one cut short by t_max
//! crosses once), with a watertight method on the BVH.

use std::path::Path;

use tuvcast::lab::glb_writer::mesh_glb;
use tuvcast::procedural::icosphere;

use crate::common::cli::tuvcast;

fn sphere_glb(path: &Path) {
    std::fs::write(path, mesh_glb(&icosphere(2), "sphere")).unwrap();
}

/// An NPY file's shape and elements of type `T`.
fn npy<T: npyz::Deserialize>(p: &Path) -> (Vec<usize>, Vec<T>) {
    let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().iter().map(|&s| s as usize).collect();
    let data = npy
        .into_vec::<T>()
        .unwrap_or_else(|e| panic!("{}: wrong dtype: {e}", p.display()));
    (shape, data)
}

fn u32s(p: &Path) -> (Vec<usize>, Vec<u32>) {
    npy(p)
}

fn f32s(p: &Path) -> (Vec<usize>, Vec<f32>) {
    npy(p)
}

#[test]
fn rays_any_count_and_list_write_their_documented_layouts_watertight_bvh() {
    let dir = std::env::temp_dir().join(format!("tuvcast_rays_queries_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("sphere.glb");
    sphere_glb(&scene);
    // (N, 8): through the centre; beside the sphere; through the centre but t_max stops it
    // inside (one crossing); from inside (one crossing).
    let inf = f32::INFINITY;
    let rays: Vec<f32> = [
        [-3.0, 0.1, 0.2, 1.0, 0.0, 0.0, 0.0, inf],
        [-3.0, 2.0, 0.0, 1.0, 0.0, 0.0, 0.0, inf],
        [-3.0, 0.1, 0.2, 1.0, 0.0, 0.0, 0.0, 3.0],
        [0.0, 0.1, 0.2, 0.0, 0.0, 2.0, 0.0, inf],
    ]
    .concat();
    let rays_path = dir.join("rays.npy");
    std::fs::write(&rays_path, tuvcast::io::encode_npy(&[4, 8], &rays).unwrap()).unwrap();
    let run = |flag: &str, out: &Path| {
        let o = tuvcast()
            .args([
                "rays",
                scene.to_str().unwrap(),
                rays_path.to_str().unwrap(),
                flag,
            ])
            .args([
                "-o",
                out.to_str().unwrap(),
                "--method",
                "watertight",
                "--accel",
                "bvh",
            ])
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{flag}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let any = dir.join("any.npy");
    run("--any", &any);
    assert_eq!(npy::<u8>(&any), (vec![4], vec![1, 0, 1, 1]));
    let count = dir.join("count.npy");
    run("--count", &count);
    assert_eq!(u32s(&count), (vec![4], vec![2, 0, 1, 1]));
    let list = dir.join("list.npy");
    run("--list", &list);
    assert_eq!(u32s(&list), (vec![5], vec![0, 2, 2, 3, 4]));
    let (shape, t) = f32s(&dir.join("list_t.npy"));
    assert_eq!(shape, [4]);
    // Sorted per ray; the unit sphere's radius bounds the crossings (icosphere vertices lie on
    // it, faces inside it): t within [2, 4] for the first ray, in units of its direction.
    assert!(t[0] < t[1] && t[0] > 2.0 && t[1] < 4.0, "{t:?}");
    assert_eq!(t[2], t[0]);
    assert!(t[3] > 0.35 && t[3] < 0.4, "{t:?}");
    assert_eq!(f32s(&dir.join("list_uv.npy")).0, [4, 2]);
    let (shape, ids) = u32s(&dir.join("list_ids.npy"));
    assert_eq!(shape, [4]);
    assert!(ids.iter().all(|&i| i < 320), "{ids:?}");
    assert_eq!(u32s(&dir.join("list_instance_ids.npy")).1, [0, 0, 0, 0]);
    let _ = std::fs::remove_dir_all(&dir);
}
