//! Subcommands of the `tuvcast` binary.

pub mod bench;
pub mod camera_args;
pub mod cameras_file;
pub mod diff;
pub mod info;
pub mod limit_args;
pub mod query;
pub mod rays;
pub mod render;

use std::path::{Path, PathBuf};

/// The bundled default scene, compiled in so `tuvcast render` works from any folder.
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../assets/default.glb");

/// Loads `path`, or the bundled default scene when `None`.
#[allow(dead_code)] // kept for callers without limit options
pub fn load_scene(
    path: Option<&Path>,
    scene: Option<usize>,
) -> tuvcast::Result<(tuvcast::Scene, PathBuf)> {
    load_scene_with(path, scene, tuvcast::Limits::default())
}

/// [`load_scene`] with resource limits (`--max-triangles` etc., see [`limit_args`]).
pub fn load_scene_with(
    path: Option<&Path>,
    scene: Option<usize>,
    limits: tuvcast::Limits,
) -> tuvcast::Result<(tuvcast::Scene, PathBuf)> {
    let opts = tuvcast::LoadOptions::default()
        .with_scene(scene)
        .with_limits(limits);
    match path {
        Some(p) => Ok((tuvcast::load(p, &opts)?, p.to_path_buf())),
        None => {
            let name = PathBuf::from("<bundled assets/default.glb>");
            Ok((
                tuvcast::load_slice(DEFAULT_SCENE, None, &name, &opts)?,
                name,
            ))
        }
    }
}

/// Parses "x,y,z".
pub fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v = parse_list(s, 3)?;
    Ok([v[0], v[1], v[2]])
}

/// Parses "fx,fy,cx,cy".
pub fn parse_vec4(s: &str) -> Result<[f64; 4], String> {
    let v = parse_list(s, 4)?;
    Ok([v[0], v[1], v[2], v[3]])
}

fn parse_list(s: &str, n: usize) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}")))
        .collect::<Result<_, _>>()?;
    if v.len() != n {
        return Err(format!(
            "expected {n} comma-separated numbers, got {}",
            v.len()
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err("numbers must be finite".into());
    }
    Ok(v)
}
