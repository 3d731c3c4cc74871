//! The registry of every generated region in README.md and docs/ (see [`super::regions`]):
//! its name, the Markdown file it sits in, the committed JSON it is rendered from, the
//! renderer, and the command that writes that JSON. `tuvcast bench tables` re-renders every
//! region from the committed JSON (`--check`: compares instead, and also finds any table typed
//! outside a region); a bench that writes one of these JSON files calls [`refresh`] so that
//! the regions reading it follow.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::Value;

use super::{
    docs_crossover, docs_drivers, docs_methods, docs_perf, docs_reference, instancing_docs, regions,
};

/// A region's renderer: its name and the parsed JSON of its sources, in order.
type Render = fn(&str, &[Value]) -> Result<String>;

pub struct Region {
    pub name: &'static str,
    /// The Markdown file, relative to the repository root.
    pub doc: &'static str,
    /// The committed JSON files it renders from, relative to the root (none: from the code).
    pub sources: &'static [&'static str],
    pub render: Render,
    /// What writes the sources (for [`Region::under`]).
    pub source_command: &'static str,
}

impl Region {
    /// The line under the region's end marker.
    pub fn under(&self) -> String {
        let from = if self.sources.is_empty() {
            "the code's own metadata".to_string()
        } else {
            self.sources
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(" and ")
        };
        format!(
            "{} from {from} ({}).",
            regions::written_by("tuvcast bench tables"),
            self.source_command
        )
    }

    fn render(&self, root: &Path) -> Result<String> {
        let mut vs = Vec::new();
        for s in self.sources {
            let p = root.join(s);
            let text = std::fs::read_to_string(&p).with_context(|| p.display().to_string())?;
            vs.push(serde_json::from_str(&text).with_context(|| p.display().to_string())?);
        }
        (self.render)(self.name, &vs).with_context(|| format!("rendering region {}", self.name))
    }
}

const PROSE: &[&str] = &["docs/tables.json"];
const PROSE_CMD: &str = "reference text, edited in that file";
const METHODS: &[&str] = &["docs/methods.json"];
// Tables in the same form as the reference text, written by the Python package's scripts.
const PY_OPEN3D: &[&str] = &["docs/python_open3d.json"];
const PY_OPEN3D_CMD: &str = "`target/peers/bin/python scripts/peers/open3d_python.py --out docs`, with the tuvcast wheel installed there";
const INSTANCING: &[&str] = &["docs/instancing.json"];
const INSTANCING_CMD: &str = "`tuvcast bench instancing --repeat 11 --out docs`";
const METHODS_CMD: &str = "`tuvcast bench methods --width 128 --height 96 --repeat 5 --real-dir tests/conformance --real-dir /usr/share/assimp/models/glTF2 --out docs`";

const fn region(
    name: &'static str,
    doc: &'static str,
    sources: &'static [&'static str],
    render: Render,
    source_command: &'static str,
) -> Region {
    Region {
        name,
        doc,
        sources,
        render,
        source_command,
    }
}

/// Every region, in no particular order.
pub fn all() -> Vec<Region> {
    let prose = |name, doc| region(name, doc, PROSE, docs_reference::prose, PROSE_CMD);
    vec![
        prose("readme_camera_options", "README.md"),
        prose("readme_output_files", "README.md"),
        prose("readme_conventions", "README.md"),
        region(
            "readme_kernel_speed",
            "README.md",
            &["docs/bench_kernel_mesa25.json", "docs/bench_kernel_mesa22.json"],
            docs_perf::kernel_speed,
            "`tuvcast bench kernel --method mt97 --repeat 5 --json docs/bench_kernel_mesa25.json`, and the same under `scripts/with-stock-mesa.sh` for Mesa 22.3",
        ),
        region(
            "methods_reference",
            "docs/methods.md",
            &[],
            docs_reference::methods,
            "`Method`'s functions, as `tuvcast info --methods` prints them",
        ),
        region(
            "methods_before_after",
            "docs/methods.md",
            METHODS,
            docs_methods::before_after,
            METHODS_CMD,
        ),
        region(
            "methods_candidates",
            "docs/methods.md",
            &["docs/methods_candidates.json"],
            |_, v| Ok(super::candidates_table::candidates_markdown(&v[0])),
            "`WGPU_ADAPTER_NAME=llvmpipe tuvcast bench candidates --width 128 --height 96 --repeat 301 --real-dir tests/conformance --real-dir /usr/share/assimp/models/glTF2 --out docs`",
        ),
        region(
            "methods_results",
            "docs/methods.md",
            METHODS,
            docs_methods::results,
            METHODS_CMD,
        ),
        region(
            "methods_per_suite",
            "docs/methods.md",
            METHODS,
            docs_methods::per_suite,
            METHODS_CMD,
        ),
        region(
            "accel_bindings",
            "docs/accel.md",
            &[],
            docs_reference::bvh_bindings,
            "the binding map and `gpu::scene`'s split constants, at lavapipe's 128 MiB per binding",
        ),
        region(
            "accel_crossover",
            "docs/accel.md",
            &["docs/crossover.json"],
            |_, v| docs_crossover::markdown(&v[0]),
            "`tuvcast bench crossover --out docs`",
        ),
        region(
            "accel_embree",
            "docs/accel.md",
            &["benches/results/accel-tuvcast.json", "benches/results/accel-embree.json"],
            docs_perf::accel_embree,
            "`tuvcast bench accel --kernels wide-quad,quad,packet,plain --export /tmp/accel --json ...` and `benches/embree/bench_embree.py`, see above",
        ),
        region(
            "accel_ray_query",
            "docs/accel.md",
            &["docs/ray_query.json"],
            docs_perf::ray_query,
            "the `tuvcast bench accel --ray-query ... --json docs/ray_query.json` above",
        ),
        region(
            "cli_whole_render",
            "docs/cli.md",
            &["docs/cli.json"],
            |_, v| Ok(super::cli_table::markdown(&v[0])),
            "`tuvcast bench cli --python target/peers/bin/python --out docs`",
        ),
        region(
            "drivers_mesa25_mesa26",
            "docs/drivers.md",
            &[
                "docs/drivers_accel_mesa25.json",
                "docs/drivers_accel_mesa26.json",
                "docs/cli.json",
                "docs/cli_mesa26.json",
            ],
            docs_drivers::markdown,
            "the commands under the table",
        ),
        prose("ci_exit_status", "docs/ci-diffing.md"),
        prose("ci_flags", "docs/ci-diffing.md"),
        prose("fuzz_targets", "docs/fuzzing.md"),
        region(
            "fuzz_limits",
            "docs/fuzzing.md",
            PROSE,
            docs_reference::limits,
            "the defaults from `Limits::default()`; the other columns reference text in that file",
        ),
        prose("gltf_extensions", "docs/gltf.md"),
        region(
            "gltf_conformance",
            "docs/gltf.md",
            &["docs/gltf_conformance.json"],
            docs_reference::conformance,
            "`TUVCAST_BLESS=1 cargo test --test cpu conformance`, which without `TUVCAST_BLESS` checks that file against its counts",
        ),
        region("instancing_speed", "docs/instancing.md", INSTANCING, |_, v| instancing_docs::speed(&v[0]), INSTANCING_CMD),
        region("instancing_crossover", "docs/instancing.md", INSTANCING, |_, v| instancing_docs::crossover(&v[0]), INSTANCING_CMD),
        region("instancing_update", "docs/instancing.md", INSTANCING, |_, v| instancing_docs::update(&v[0]), INSTANCING_CMD),
        region("instancing_memory", "docs/instancing.md", INSTANCING, |_, v| instancing_docs::memory(&v[0]), INSTANCING_CMD),
        prose("rays_open3d", "docs/rays.md"),
        prose("rays_buffers", "docs/rays.md"),
        prose("query_layouts", "docs/query.md"),
        region(
            "rays_speed",
            "docs/rays.md",
            &["docs/rays.json"],
            |_, v| Ok(super::rays_table::markdown(&v[0])),
            "`tuvcast bench rays --repeat 3 --python target/peers/bin/python --out docs`",
        ),
        prose("python_open3d_methods", "docs/python.md"),
        region("python_open3d_agreement", "docs/python.md", PY_OPEN3D, docs_reference::prose, PY_OPEN3D_CMD),
        region("python_open3d_speed", "docs/python.md", PY_OPEN3D, docs_reference::prose, PY_OPEN3D_CMD),
        region(
            "python_ray_workers",
            "docs/python.md",
            &["docs/python_ray.json"],
            docs_reference::prose,
            "`python python/examples/ray_throughput.py assets/default.glb --out docs`, in a venv with the tuvcast wheel and ray",
        ),
        region(
            "points_open3d",
            "docs/query.md",
            &["docs/points.json"],
            |_, v| Ok(super::points_table::markdown(&v[0])),
            "`tuvcast bench points --repeat 3 --python target/peers/bin/python --out docs`",
        ),
        region(
            "views_speed",
            "docs/views.md",
            &["docs/views.json"],
            |_, v| Ok(super::views_table::markdown(&v[0])),
            "`tuvcast bench views --out docs`, release build",
        ),
        region(
            "hits_speed",
            "docs/rays.md",
            &["docs/hits.json"],
            |_, v| Ok(super::hits_table::markdown(&v[0])),
            "`tuvcast bench hits --repeat 3 --python target/peers/bin/python --out docs`",
        ),
    ]
}

/// The Markdown files every table of which must sit in a region: README.md and docs/*.md.
fn documents(root: &Path) -> Result<Vec<PathBuf>> {
    let mut out = vec![root.join("README.md")];
    let docs = root.join("docs");
    let rd = std::fs::read_dir(&docs).with_context(|| docs.display().to_string())?;
    let mut md: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    md.sort();
    out.extend(md);
    Ok(out)
}

/// Every document with its regions re-rendered: (path, current text, rendered text).
fn render_all(root: &Path) -> Result<Vec<(PathBuf, String, String)>> {
    let regs = all();
    let mut out = Vec::new();
    for path in documents(root)? {
        let old = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
        let rel = path.strip_prefix(root).unwrap_or(&path);
        let mut new = old.clone();
        for name in regions::names(&old) {
            let Some(r) = regs.iter().find(|r| r.name == name) else {
                bail!(
                    "{}: region {name:?} is not in the registry (src/cli/bench/docs_tables.rs)",
                    rel.display()
                );
            };
            if Path::new(r.doc) != rel {
                bail!("{}: region {name:?} belongs in {}", rel.display(), r.doc);
            }
            new = regions::replace(&new, name.as_str(), &r.render(root)?, &r.under())?;
        }
        out.push((path, old, new));
    }
    for r in &regs {
        if !out.iter().any(|(p, old, _)| {
            p.ends_with(r.doc) && regions::names(old).iter().any(|n| n == r.name)
        }) {
            bail!("region {} is missing from {}", r.name, r.doc);
        }
    }
    Ok(out)
}

/// What `--check` finds: regions whose committed text differs from what their JSON renders
/// to, and tables typed outside a region. Empty when the docs are as the commands write them.
pub fn problems(root: &Path) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for (path, old, new) in render_all(root)? {
        let rel = path
            .strip_prefix(root)
            .unwrap_or(&path)
            .display()
            .to_string();
        for name in regions::names(&old) {
            let (a, b) = (regions::read(&old, &name)?, regions::read(&new, &name)?);
            if a != b {
                out.push(format!(
                    "{rel}: region {name} differs from what its JSON renders to (run `tuvcast bench tables`)"
                ));
            }
        }
        for line in regions::typed_tables(&old) {
            out.push(format!(
                "{rel}:{line}: a table outside a generated region (register it in src/cli/bench/docs_tables.rs)"
            ));
        }
    }
    Ok(out)
}

/// After a bench wrote `json`: re-renders the regions that read it, where `json` is one of
/// the committed sources under the current directory (a bench run from the repository root
/// with `--out docs`); elsewhere it does nothing.
pub fn refresh(json: &Path) -> Result<()> {
    let root = std::env::current_dir()?;
    let Ok(written) = json.canonicalize() else {
        return Ok(());
    };
    let regs = all();
    let hit: Vec<&Region> = regs
        .iter()
        .filter(|r| {
            r.sources
                .iter()
                .any(|s| root.join(s).canonicalize().ok().as_deref() == Some(written.as_path()))
        })
        .collect();
    for r in hit {
        let path = root.join(r.doc);
        let md = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
        let new = regions::replace(&md, r.name, &r.render(&root)?, &r.under())?;
        std::fs::write(&path, new).with_context(|| path.display().to_string())?;
        println!("rewrote region {} in {}", r.name, r.doc);
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct TablesArgs {
    /// The repository root (README.md and docs/ under it).
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// Compare instead of writing: exit with an error if a region differs from what its JSON
    /// renders to, or a table sits outside a region.
    #[arg(long)]
    pub check: bool,
}

/// `tuvcast bench tables`.
pub fn run(a: &TablesArgs) -> Result<()> {
    if a.check {
        let p = problems(&a.root)?;
        if p.is_empty() {
            println!("every region is as its JSON renders it; no table outside a region");
            return Ok(());
        }
        bail!("{}", p.join("\n"));
    }
    for (path, old, new) in render_all(&a.root)? {
        if old != new {
            std::fs::write(&path, &new).with_context(|| path.display().to_string())?;
            println!("rewrote {}", path.display());
        }
    }
    Ok(())
}
