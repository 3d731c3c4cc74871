//! The methods suite's real scenes: every glTF file under `--real-dir` that is valid and has
//! geometry, rendered through its framing camera by each method on the default path
//! (`Accel::Auto`: a BVH from 16 triangles on) and by `mt-f64`, the f64 reference. Per method,
//! the pixels whose hit mask or triangle id differs from the reference's: how much real surface
//! a method loses (or invents) on files nobody here wrote, next to the synthetic suite.
//!
//! A file is valid unless a glTF-Validator report beside it (`<file>.report.json`, as in the
//! validator's test suite, or `ValidatorResults/<stem>.json`, as in the Asset Generator's)
//! counts errors; a file without a report counts as valid. Files that do not load, or load
//! with no triangle, are left out and counted.
//!
//! Each file is also rendered scaled by 2^k for every `--real-scale` exponent k (the camera
//! frames the scaled bounds, so the exact image is the same): the test files are about a unit
//! across, and a model in metres with millimetre detail is the case where a fixed-magnitude
//! epsilon loses surface.

use std::path::{Path, PathBuf};

use anyhow::Result;
use tuvcast::{Camera, Frame, Geometry, Method, RayCasterOptions, Renderer, MISS_ID};

/// The flags that choose the real files and how they are rendered (`bench methods` and
/// `bench candidates`).
#[derive(clap::Args, Clone, Debug)]
pub struct RealArgs {
    /// Folders whose valid glTF files are the real scenes of the accuracy column (rendered
    /// against mt-f64; e.g. also /usr/share/assimp/models/glTF2).
    #[arg(long = "real-dir", default_value = "tests/conformance")]
    pub real_dirs: Vec<PathBuf>,
    /// Exponents k: each real file is also rendered scaled by 2^k (0: as it is; -10: a model
    /// about a unit across becomes about a millimetre).
    #[arg(
        long = "real-scale",
        value_delimiter = ',',
        allow_negative_numbers = true,
        default_value = "0,-10"
    )]
    pub real_scales: Vec<i32>,
    /// Image width and height of each real-scene render.
    #[arg(long, default_value_t = 128)]
    pub real_width: u32,
    #[arg(long, default_value_t = 96)]
    pub real_height: u32,
}

/// [`load`] with the flags' folders, scales and size.
pub fn load_args(a: &RealArgs) -> Result<RealSet> {
    load(&a.real_dirs, &a.real_scales, a.real_width, a.real_height)
}

/// One method against the reference, summed over the files.
#[derive(serde::Serialize, Clone, Debug, Default)]
pub struct RealAccuracy {
    /// The scenes were scaled by 2^scale_exp.
    pub scale_exp: i32,
    pub files: usize,
    pub pixels: u64,
    /// Pixels the reference hits.
    pub reference_hits: u64,
    /// Pixels hit by one of the two only.
    pub mask_diff: u64,
    /// Of those, hit by the reference only (surface lost).
    pub lost: u64,
    /// Pixels both hit, on different triangles.
    pub id_diff: u64,
    /// Files with at least one mask difference.
    pub files_with_mask_diff: usize,
    /// The files with the most mask differences (file, pixels), most first, at most 8.
    pub worst: Vec<(String, u64)>,
}

impl RealAccuracy {
    /// Mask differences per reference hit.
    pub fn mask_rate(&self) -> f64 {
        self.mask_diff as f64 / self.reference_hits.max(1) as f64
    }
}

/// A loaded real scene (scaled by 2^scale_exp) and its camera.
pub struct RealScene {
    pub name: String,
    pub scale_exp: i32,
    pub geometry: Geometry,
    pub camera: Camera,
}

/// What was found under the folders: the scenes, and the files left out.
pub struct RealSet {
    pub scenes: Vec<RealScene>,
    pub invalid: usize,
    pub refused: usize,
    pub empty: usize,
}

/// Every `.gltf`/`.glb` under `dir`, sorted, recursively (none where `dir` does not exist).
fn models(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            models(&p, out);
        } else if matches!(p.extension().and_then(|e| e.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

/// The error count of the validator report beside `model`, if there is one.
fn report_errors(model: &Path) -> Option<u64> {
    let file = model.file_name()?.to_str()?;
    let stem = file.rsplit_once('.')?.0;
    let beside = model.with_file_name(format!("{file}.report.json"));
    let generator = model
        .parent()?
        .join("ValidatorResults")
        .join(format!("{stem}.json"));
    [beside, generator].iter().find_map(|p| {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()?;
        v.pointer("/issues/numErrors")?.as_u64()
    })
}

/// Loads the valid files with geometry under `dirs`, each scaled by 2^k for every k of
/// `scale_exps`, with its framing camera.
pub fn load(dirs: &[PathBuf], scale_exps: &[i32], width: u32, height: u32) -> Result<RealSet> {
    let mut files = Vec::new();
    for d in dirs {
        models(d, &mut files);
    }
    let mut set = RealSet {
        scenes: Vec::new(),
        invalid: 0,
        refused: 0,
        empty: 0,
    };
    for f in files {
        if report_errors(&f).is_some_and(|n| n > 0) {
            set.invalid += 1;
            continue;
        }
        let Ok(scene) = tuvcast::load(&f, &Default::default()) else {
            set.refused += 1;
            continue;
        };
        let geometry = scene.geometry();
        if geometry.triangle_count() == 0 {
            set.empty += 1;
            continue;
        }
        for &k in scale_exps {
            // A power of two: exact, so the f64 reference sees the same scene, scaled.
            let s = 2f32.powi(k);
            let g = Geometry::new(
                geometry.positions.iter().map(|p| *p * s).collect(),
                geometry.triangles.clone(),
            );
            let camera = Camera::framing(&g.bounds(), width, height)?;
            set.scenes.push(RealScene {
                name: f.display().to_string(),
                scale_exp: k,
                geometry: g,
                camera,
            });
        }
    }
    Ok(set)
}

/// Every scene rendered by `method` on the default path.
pub fn render_all(method: Method, scenes: &[RealScene]) -> Result<Vec<Frame>> {
    let mut r = Renderer::new(RayCasterOptions::default().with_method(method))?;
    render_with(&mut r, scenes)
}

/// Every scene rendered by `r` on the default path (`r`'s upload options), in order.
pub fn render_with(r: &mut Renderer, scenes: &[RealScene]) -> Result<Vec<Frame>> {
    scenes
        .iter()
        .map(|s| {
            let g = r.upload(&s.geometry)?;
            Ok(r.render(&g, &s.camera, &Default::default())?)
        })
        .collect()
}

/// `frames` against the reference's, pixel by pixel, one summary per scale in `scale_exps`.
pub fn compare(
    scenes: &[RealScene],
    scale_exps: &[i32],
    frames: &[Frame],
    reference: &[Frame],
) -> Vec<RealAccuracy> {
    scale_exps
        .iter()
        .map(|&k| compare_at(scenes, k, frames, reference))
        .collect()
}

fn compare_at(scenes: &[RealScene], k: i32, frames: &[Frame], reference: &[Frame]) -> RealAccuracy {
    let mut acc = RealAccuracy {
        scale_exp: k,
        ..Default::default()
    };
    let mut per_file = Vec::new();
    for ((s, f), e) in scenes.iter().zip(frames).zip(reference) {
        if s.scale_exp != k {
            continue;
        }
        acc.files += 1;
        let mut mask = 0;
        for (&a, &b) in f.ids.iter().zip(&e.ids) {
            acc.pixels += 1;
            acc.reference_hits += (b != MISS_ID) as u64;
            if (a == MISS_ID) != (b == MISS_ID) {
                mask += 1;
                acc.lost += (a == MISS_ID) as u64;
            } else if a != b {
                acc.id_diff += 1;
            }
        }
        acc.mask_diff += mask;
        if mask > 0 {
            acc.files_with_mask_diff += 1;
            per_file.push((s.name.clone(), mask));
        }
    }
    per_file.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    per_file.truncate(8);
    acc.worst = per_file;
    acc
}
