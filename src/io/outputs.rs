//! Which files of a render folder a caller asks for: the group names `tuvcast render --outputs`
//! takes (`t`, `z`, `uv`, `ids`, `mask`, `exr`, `png`, `sources`, `json`, or `all`), each a
//! fixed set of the [`RENDER_FILES`]. One place says which name means which files, so that the
//! CLI, its help text and the writer agree, and the render can skip computing what no asked
//! file needs.

use super::files::*;
use crate::error::{Error, Result};

/// One name `--outputs` takes and the files it stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputGroup {
    pub name: &'static str,
    pub files: &'static [&'static str],
}

/// Every group, in the order of [`RENDER_FILES`]; together they are every render file, each
/// in exactly one group (tested).
pub const OUTPUT_GROUPS: [OutputGroup; 9] = [
    group("t", &[T_NPY]),
    group("z", &[Z_NPY]),
    group("uv", &[UV_NPY]),
    group("ids", &[IDS_NPY]),
    group("mask", &[MASK_NPY]),
    group("exr", &[DEPTH_EXR, BARY_EXR]),
    group("png", &[DEPTH_PNG, BARY_PNG, IDS_PNG, INSTANCE_PNG]),
    group(
        "sources",
        &[
            INSTANCE_IDS_NPY,
            MESH_IDS_NPY,
            PRIMITIVE_IDS_NPY,
            PRIMITIVE_TRIANGLE_IDS_NPY,
        ],
    ),
    group("json", &[RENDER_JSON]),
];

/// The name that stands for every group (the default).
pub const ALL_OUTPUTS: &str = "all";

const fn group(name: &'static str, files: &'static [&'static str]) -> OutputGroup {
    OutputGroup { name, files }
}

/// A chosen subset of the [`RENDER_FILES`], kept in that order whatever order it was asked in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outputs {
    files: Vec<&'static str>,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs::all()
    }
}

impl Outputs {
    /// Every render file.
    pub fn all() -> Outputs {
        Outputs {
            files: RENDER_FILES.to_vec(),
        }
    }

    /// The files of the groups named in `list` (comma-separated; spaces around names and
    /// repeated names are allowed; [`ALL_OUTPUTS`] adds every file). An empty list, or an
    /// unknown name, is an [`Error::InvalidArgument`] that lists the names there are.
    pub fn parse(list: &str) -> Result<Outputs> {
        let mut wanted: Vec<&'static str> = Vec::new();
        for name in list.split(',').map(str::trim) {
            if name == ALL_OUTPUTS {
                wanted.extend(RENDER_FILES);
                continue;
            }
            match OUTPUT_GROUPS.iter().find(|g| g.name == name) {
                Some(g) => wanted.extend(g.files),
                None => {
                    return Err(Error::InvalidArgument(format!(
                        "unknown output {name:?}; the outputs are {}, or {ALL_OUTPUTS}",
                        group_names().join(", ")
                    )))
                }
            }
        }
        Ok(Outputs {
            files: RENDER_FILES
                .into_iter()
                .filter(|f| wanted.contains(f))
                .collect(),
        })
    }

    /// The chosen files, in the order of [`RENDER_FILES`].
    pub fn files(&self) -> &[&'static str] {
        &self.files
    }

    /// Whether `file` is chosen.
    pub fn contains(&self, file: &str) -> bool {
        self.files.contains(&file)
    }

    /// Whether any chosen file is drawn from the scene's source ids (the [`SOURCE_ID_FILES`]),
    /// so that [`crate::ids::SourceIds`] must be computed.
    pub fn needs_source_ids(&self) -> bool {
        self.files.iter().any(|f| SOURCE_ID_FILES.contains(f))
    }

    /// The names of the groups every file of which is chosen, in the order of
    /// [`OUTPUT_GROUPS`] (what `render.json` records as asked).
    pub fn group_names(&self) -> Vec<&'static str> {
        OUTPUT_GROUPS
            .iter()
            .filter(|g| g.files.iter().all(|f| self.contains(f)))
            .map(|g| g.name)
            .collect()
    }
}

/// Every group name, in order.
pub fn group_names() -> Vec<&'static str> {
    OUTPUT_GROUPS.iter().map(|g| g.name).collect()
}

/// The group a render file belongs to (`None` for a name that is not a render file).
pub fn group_of(file: &str) -> Option<&'static str> {
    OUTPUT_GROUPS
        .iter()
        .find(|g| g.files.contains(&file))
        .map(|g| g.name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_render_file_is_in_exactly_one_group_in_order() {
        let flat: Vec<&str> = OUTPUT_GROUPS
            .iter()
            .flat_map(|g| g.files)
            .copied()
            .collect();
        let mut sorted = flat.clone();
        sorted.sort();
        let mut want = RENDER_FILES.to_vec();
        want.sort();
        assert_eq!(sorted, want);
        assert_eq!(Outputs::parse("all").unwrap(), Outputs::all());
        let every = group_names().join(",");
        assert_eq!(Outputs::parse(&every).unwrap().files(), &RENDER_FILES[..]);
    }

    #[test]
    fn a_list_keeps_the_file_order_and_tells_what_it_needs() {
        let o = Outputs::parse("json, t,png,t").unwrap();
        assert_eq!(
            o.files(),
            &[
                T_NPY,
                DEPTH_PNG,
                BARY_PNG,
                IDS_PNG,
                INSTANCE_PNG,
                RENDER_JSON
            ]
        );
        assert!(
            o.needs_source_ids(),
            "instance.png is drawn from the sources"
        );
        assert_eq!(o.group_names(), ["t", "png", "json"]);
        let o = Outputs::parse("ids,mask").unwrap();
        assert!(!o.needs_source_ids());
        assert_eq!(group_of(MESH_IDS_NPY), Some("sources"));
        assert_eq!(group_of("nope.npy"), None);
    }

    #[test]
    fn unknown_and_empty_names_are_refused_with_the_names_there_are() {
        for bad in ["t,depth", "", "t,,z"] {
            let e = Outputs::parse(bad).unwrap_err().to_string();
            assert!(e.contains("unknown output"), "{bad}: {e}");
            assert!(
                e.contains("t, z, uv, ids, mask, exr, png, sources, json"),
                "{e}"
            );
        }
    }
}
