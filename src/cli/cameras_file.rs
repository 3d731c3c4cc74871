//! `tuvcast render --cameras FILE`: a JSON list of cameras, each in the forms the command
//! line's camera options take ([`CameraArgs`]), read and checked before anything renders.
//!
//! Each entry is an object with any of the keys `width`, `height`, `eye`, `target`, `up`,
//! `vfov`, `intrinsics`, `ortho`, `camera` (a glTF camera's index or name) and `cam_to_world`
//! (a 4×4 row-major pose in the glTF camera frame, as `render.json` writes it). A key an entry
//! leaves out takes the command line's value (`--width`, `--height`, ...); the rules between
//! them are the command line's. Every view must have one size (the arrays are stacked).
//! Errors name the file and the entry.

use std::path::Path;

use anyhow::{bail, Context, Result};
use glam::DMat4;
use serde::Deserialize;
use tuvcast::{Camera, Scene};

use super::camera_args::CameraArgs;

/// A glTF camera by index or by name.
#[derive(Deserialize)]
#[serde(untagged)]
enum CameraKey {
    Index(u64),
    Name(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Entry {
    width: Option<u32>,
    height: Option<u32>,
    eye: Option<[f64; 3]>,
    target: Option<[f64; 3]>,
    up: Option<[f64; 3]>,
    vfov: Option<f64>,
    intrinsics: Option<[f64; 4]>,
    ortho: Option<f64>,
    camera: Option<CameraKey>,
    cam_to_world: Option<[[f64; 4]; 4]>,
}

/// The cameras of `path` for `scene`, each entry's missing keys taken from `defaults`.
pub fn read_cameras(path: &Path, scene: &Scene, defaults: &CameraArgs) -> Result<Vec<Camera>> {
    let what = || format!("{}", path.display());
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", what()))?;
    let values: Vec<serde_json::Value> = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a JSON list of camera objects", what()))?;
    if values.is_empty() {
        bail!("{}: the list of cameras is empty", what());
    }
    let mut cameras: Vec<Camera> = Vec::with_capacity(values.len());
    for (k, v) in values.into_iter().enumerate() {
        let at = || format!("{}: camera {k}", what());
        let entry: Entry = serde_json::from_value(v).with_context(at)?;
        let camera = entry.camera(scene, defaults).with_context(at)?;
        if let Some(first) = cameras.first() {
            let (w, h) = (first.width(), first.height());
            if (camera.width(), camera.height()) != (w, h) {
                bail!(
                    "{}: camera {k} is {}x{} but camera 0 is {w}x{h}: the views are stacked, \
                     so every camera needs one size",
                    what(),
                    camera.width(),
                    camera.height()
                );
            }
        }
        cameras.push(camera);
    }
    Ok(cameras)
}

impl Entry {
    fn camera(self, scene: &Scene, defaults: &CameraArgs) -> Result<Camera> {
        let exclusive = [
            (
                "intrinsics",
                self.intrinsics.is_some(),
                &["vfov", "ortho"][..],
            ),
            ("ortho", self.ortho.is_some(), &["vfov"][..]),
            ("camera", self.camera.is_some(), &["eye", "target"][..]),
            (
                "cam_to_world",
                self.cam_to_world.is_some(),
                &["eye", "target", "camera"][..],
            ),
        ];
        let given = |k: &str| match k {
            "vfov" => self.vfov.is_some(),
            "ortho" => self.ortho.is_some(),
            "eye" => self.eye.is_some(),
            "target" => self.target.is_some(),
            "camera" => self.camera.is_some(),
            _ => false,
        };
        for (key, set, others) in exclusive {
            if let Some(o) = others.iter().find(|o| set && given(o)) {
                bail!("{key:?} and {o:?} cannot both be given");
            }
        }
        // The entry's own placement replaces the command line's whole placement.
        let placed = self.eye.is_some() || self.camera.is_some() || self.cam_to_world.is_some();
        let projected = self.intrinsics.is_some() || self.ortho.is_some() || self.vfov.is_some();
        let d = defaults;
        let args = CameraArgs {
            width: self.width.unwrap_or(d.width),
            height: self.height.or(d.height),
            eye: if placed { self.eye } else { d.eye },
            target: self.target.or(if placed { None } else { d.target }),
            up: self.up.unwrap_or(d.up),
            vfov: if projected { self.vfov } else { d.vfov },
            intrinsics: if projected {
                self.intrinsics
            } else {
                d.intrinsics
            },
            ortho: if projected { self.ortho } else { d.ortho },
            camera: match self.camera {
                Some(CameraKey::Index(i)) => Some(i.to_string()),
                Some(CameraKey::Name(n)) => Some(n),
                None if placed => None,
                None => d.camera.clone(),
            },
        };
        let camera = args.resolve(scene)?;
        match self.cam_to_world {
            None => Ok(camera),
            Some(rows) => {
                let m = DMat4::from_cols_array_2d(&rows).transpose();
                Ok(camera.with_pose(m)?)
            }
        }
    }
}
