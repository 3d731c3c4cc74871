//! `tuvcast bench cli`: the whole `tuvcast render` process as a user runs it, against a numpy +
//! Embree script that casts the same rays and saves the same NPY files
//! (scripts/peers/embree_render.py).
//!
//! Both are spawned as processes and timed from spawn to exit, at 256×192 and 2048×1536 on a
//! UV sphere of about 1M triangles written as a GLB (the lab's GLB writer), so that file
//! reading, BVH builds, device start-up and writing all count. The cast rate is taken from the
//! two sizes (extra pixels over extra time), so that what does not grow with the image (load,
//! build) cancels out. Each run's own phase split comes from render.json's timings plus the
//! write time `tuvcast render` reports in `TUVCAST_TIMINGS`. Medians of `--repeat` runs after
//! one warm-up; the two tools alternate run by run, so a load change on the machine hits both.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use serde_json::{json, Value};

use super::median;

/// The two image sizes: the small one is mostly fixed cost, the large one adds 3M rays.
pub const SIZES: [(u32, u32); 2] = [(256, 192), (2048, 1536)];

#[derive(Args, Debug)]
pub struct CliArgs {
    /// About this many triangles in the sphere (K/M suffixes).
    #[arg(long, default_value = "1M", value_parser = crate::cli::limit_args::parse_count)]
    pub triangles: u64,
    /// Timed runs per tool and size (the median is reported), after one warm-up run.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// A python with numpy, trimesh and embreex, for the peer (e.g.
    /// target/peers/bin/python); without it only tuvcast is timed.
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// What `tuvcast render` writes (its --outputs; the peer writes t, z, uv, ids, mask).
    #[arg(long, default_value = "all")]
    pub outputs: String,
    /// Scratch folder for the scene and the renders.
    #[arg(long, default_value = "target/bench-cli")]
    pub work: PathBuf,
    /// Folder for cli.json (with `docs`, from the repository root, docs/cli.md's table is
    /// rewritten too).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The sphere as a one-node GLB.
fn write_sphere(path: &Path, triangles: usize) -> Result<usize> {
    let g = tuvcast::procedural::uv_sphere_about(triangles);
    write_glb(path, &g, "sphere")?;
    Ok(g.triangle_count())
}

/// `g` as a one-node GLB whose node is called `name`.
pub fn write_glb(path: &Path, g: &tuvcast::Geometry, name: &str) -> Result<()> {
    let glb = tuvcast::lab::glb_writer::mesh_glb(g, name);
    std::fs::write(path, glb).with_context(|| path.display().to_string())
}

/// Whether `python` can run the peer scripts (embreex, numpy, trimesh); else why not.
pub(super) fn peer_note(python: Option<&Path>) -> Option<String> {
    let Some(p) = python else {
        return Some("no --python given: Embree not timed".into());
    };
    let probe = Command::new(p)
        .args(["-c", "import embreex, numpy, trimesh"])
        .output();
    match probe {
        Ok(o) if o.status.success() => None,
        _ => Some(format!(
            "{} cannot import embreex, numpy and trimesh: Embree not timed",
            p.display()
        )),
    }
}

/// A command that runs this tuvcast binary again, on the driver this process runs on: through
/// the runner `TUVCAST_SPAWN_THROUGH` names where one is set (scripts/with-mesa26.sh, whose
/// sid loader is then this process's executable, the binary its `argv[0]`), else this
/// executable as it is. Never a child on another driver.
fn tuvcast_command() -> Result<Command> {
    match std::env::var_os("TUVCAST_SPAWN_THROUGH").filter(|r| !r.is_empty()) {
        Some(runner) => {
            let bin = std::env::args_os()
                .next()
                .context("no argv[0] to start tuvcast again")?;
            let mut c = Command::new(runner);
            c.arg(bin);
            Ok(c)
        }
        None => Ok(Command::new(std::env::current_exe()?)),
    }
}

/// Runs `cmd` to completion; its wall time in ms. A failure is an error with its stderr.
pub(super) fn timed(mut cmd: Command) -> Result<f64> {
    let t = Instant::now();
    let out = cmd.output().with_context(|| format!("{cmd:?}"))?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    if !out.status.success() {
        bail!(
            "{cmd:?} failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(ms)
}

pub(super) fn read_json(path: &Path) -> Result<Value> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    Ok(serde_json::from_str(&text)?)
}

/// One tool at one size: every timed run's wall time and phases.
#[derive(Default)]
struct Case {
    wall: Vec<f64>,
    phases: Vec<(&'static str, Vec<f64>)>,
}

impl Case {
    fn push(&mut self, wall: f64, phases: &[(&'static str, f64)]) {
        self.wall.push(wall);
        for &(name, v) in phases {
            match self.phases.iter_mut().find(|(n, _)| *n == name) {
                Some((_, list)) => list.push(v),
                None => self.phases.push((name, vec![v])),
            }
        }
    }

    /// The median run's wall time and phases (one run's, so the phases add up to its wall
    /// time but for the rest), and every run's wall time.
    fn json(&self, (w, h): (u32, u32)) -> Value {
        let wall = median(self.wall.clone());
        let at = self
            .wall
            .iter()
            .position(|&x| x == wall)
            .expect("the median is a run");
        let mut phases = serde_json::Map::new();
        for (name, v) in &self.phases {
            phases.insert(name.to_string(), json!(v[at]));
        }
        json!({
            "width": w,
            "height": h,
            "wall_ms": wall,
            "runs_wall_ms": self.wall,
            "phases_ms": phases,
        })
    }
}

/// tuvcast's phases from its `TUVCAST_TIMINGS` file: load, upload (device and BVH build),
/// render (cast and readback), write (source ids, metadata and every file).
fn tuvcast_phases(t: &Value) -> Result<Vec<(&'static str, f64)>> {
    let f = |k: &str| {
        t[k].as_f64()
            .with_context(|| format!("timings have no {k}: {t}"))
    };
    Ok(vec![
        ("load", f("load_and_camera")?),
        ("upload", f("device_and_upload")?),
        ("render", f("render_and_readback")?),
        ("write", f("source_ids")? + f("metadata")? + f("write")?),
    ])
}

fn peer_phases(t: &Value) -> Result<Vec<(&'static str, f64)>> {
    let f = |k: &str| t[k].as_f64().with_context(|| format!("peer timings: {t}"));
    Ok(vec![
        ("load", f("load")?),
        ("upload", f("build")?),
        ("render", f("rays")? + f("cast")?),
        ("write", f("write")?),
    ])
}

/// The share of pixels whose mask.npy agrees in two render folders.
fn mask_agreement(a: &Path, b: &Path) -> Result<f64> {
    let read = |d: &Path| -> Result<Vec<u8>> {
        match tuvcast::io::read_npy(&d.join("mask.npy"))?.data {
            tuvcast::io::NpyData::U8(v) => Ok(v),
            _ => bail!("{}: mask.npy is not uint8", d.display()),
        }
    };
    let (x, y) = (read(a)?, read(b)?);
    if x.len() != y.len() {
        bail!("mask sizes differ: {} and {}", x.len(), y.len());
    }
    let same = x.iter().zip(&y).filter(|(p, q)| p == q).count();
    Ok(same as f64 / x.len() as f64)
}

/// The cast rate from the two sizes, in Mrays/s: extra pixels over extra wall time.
fn rate(cases: &[Value]) -> Option<f64> {
    let px = |c: &Value| c["width"].as_f64().unwrap_or(0.0) * c["height"].as_f64().unwrap_or(0.0);
    let (s, l) = (cases.first()?, cases.last()?);
    let dt = l["wall_ms"].as_f64()? - s["wall_ms"].as_f64()?;
    (dt > 0.0).then(|| (px(l) - px(s)) / dt / 1e3)
}

pub fn run(a: &CliArgs) -> Result<()> {
    if a.repeat == 0 {
        bail!("--repeat must be at least 1");
    }
    let outputs = tuvcast::io::Outputs::parse(&a.outputs)?;
    if !outputs.contains(tuvcast::io::RENDER_JSON) {
        bail!(
            "--outputs must include json: the bench reads the camera and adapter from render.json"
        );
    }
    std::fs::create_dir_all(&a.work).with_context(|| a.work.display().to_string())?;
    let glb = a.work.join("sphere.glb");
    let triangles = write_sphere(&glb, a.triangles as usize)?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/peers/embree_render.py");
    let peer_note = peer_note(a.python.as_deref());
    if let Some(n) = &peer_note {
        eprintln!("bench cli: {n}");
    }
    let timings = a.work.join("timings.json");
    let (mut ours, mut peers) = (Vec::new(), Vec::new());
    let mut adapter = Value::Null;
    let mut agreement = Value::Null;
    for size in SIZES {
        let (w, h) = size;
        let dir = a.work.join(format!("tuvcast_{w}x{h}"));
        let peer_dir = a.work.join(format!("embree_{w}x{h}"));
        let camera = a.work.join(format!("camera_{w}x{h}.json"));
        let (ws, hs) = (w.to_string(), h.to_string());
        let render = || {
            let mut c = tuvcast_command()?;
            c.arg("render").arg(&glb).arg("-o").arg(&dir);
            c.args(["--width", &ws, "--height", &hs]);
            c.args(["--eye", "0,0.3,2.6", "--target", "0,0,0", "--vfov", "50"]);
            c.args(["--outputs", &a.outputs]);
            c.env("TUVCAST_TIMINGS", &timings);
            Ok::<_, anyhow::Error>(c)
        };
        let peer = |py: &Path| {
            let mut c = Command::new(py);
            c.arg(&script).arg(&glb).arg("--camera").arg(&camera);
            c.arg("--out").arg(&peer_dir).arg("--timings").arg(&timings);
            c
        };
        let (mut case, mut peer_case) = (Case::default(), Case::default());
        for run in 0..=a.repeat {
            let wall = timed(render()?)?;
            let meta = read_json(&dir.join("render.json"))?;
            if run == 0 {
                // The peer casts exactly the rays of tuvcast's camera.
                let cam = json!({ "camera": meta["camera"], "image": meta["image"] });
                std::fs::write(&camera, serde_json::to_vec_pretty(&cam)?)?;
                adapter = meta["adapter"].clone();
            } else {
                case.push(wall, &tuvcast_phases(&read_json(&timings)?)?);
            }
            if let (Some(py), None) = (&a.python, &peer_note) {
                let wall = timed(peer(py))?;
                if run > 0 {
                    peer_case.push(wall, &peer_phases(&read_json(&timings)?)?);
                }
            }
        }
        eprintln!(
            "bench cli: {w}x{h}: tuvcast {:.0} ms{}",
            median(case.wall.clone()),
            if peer_case.wall.is_empty() {
                String::new()
            } else {
                format!(", Embree script {:.0} ms", median(peer_case.wall.clone()))
            }
        );
        ours.push(case.json(size));
        if !peer_case.wall.is_empty() {
            peers.push(peer_case.json(size));
            if outputs.contains(tuvcast::io::MASK_NPY) {
                agreement = json!(mask_agreement(&dir, &peer_dir)?);
            }
        }
    }
    let big = ours.last().expect("two sizes");
    let write_share = big["phases_ms"]["write"].as_f64().unwrap_or(0.0)
        / big["wall_ms"].as_f64().unwrap_or(f64::NAN);
    let (r_ours, r_peer) = (rate(&ours), rate(&peers));
    let v = json!({
        "command": format!(
            "tuvcast bench cli --triangles {} --repeat {} --outputs {}{} --out docs",
            a.triangles,
            a.repeat,
            a.outputs,
            if a.python.is_some() { " --python target/peers/bin/python" } else { "" }
        ),
        "adapter": adapter,
        "triangles": triangles,
        "repeat": a.repeat,
        "outputs": a.outputs,
        "peer_outputs": "t,z,uv,ids,mask",
        "tuvcast": ours,
        "embree": if peers.is_empty() { Value::Null } else { json!(peers) },
        "embree_note": peer_note,
        "rate_mrays_per_s": { "tuvcast": r_ours, "embree": r_peer },
        "rate_ratio": r_ours.zip(r_peer).map(|(x, y)| x / y),
        "write_share_at_largest": write_share,
        "mask_agreement_at_largest": agreement,
    });
    let table = super::cli_table::markdown(&v);
    super::emit(&v, &table, a.out.as_deref(), "cli.json")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rate_is_extra_rays_over_extra_time() {
        let cases = [
            json!({ "width": 256, "height": 192, "wall_ms": 1000.0 }),
            json!({ "width": 2048, "height": 1536, "wall_ms": 4000.0 }),
        ];
        let want = (2048.0 * 1536.0 - 256.0 * 192.0) / 3000.0 / 1e3;
        assert!((rate(&cases).unwrap() - want).abs() < 1e-12);
        assert_eq!(rate(&cases[..0]), None);
        let flat = [cases[0].clone(), cases[0].clone()];
        assert_eq!(rate(&flat), None, "no extra time, no rate");
    }

    #[test]
    fn a_case_reports_the_median_runs_own_phases() {
        let mut c = Case::default();
        for (wall, write) in [(30.0, 3.0), (10.0, 1.0), (20.0, 2.0)] {
            c.push(wall, &[("write", write)]);
        }
        let v = c.json((4, 2));
        assert_eq!(v["wall_ms"], json!(20.0));
        assert_eq!(v["phases_ms"]["write"], json!(2.0));
        assert_eq!(v["runs_wall_ms"], json!([30.0, 10.0, 20.0]));
    }
}
