//! Writing files never half-written: each one fills a temporary file next to its target and is
//! renamed into place, and a set of files is renamed only once all of them were written.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

struct Pending {
    target: PathBuf,
    temp: tempfile::NamedTempFile,
}

/// A set of files written all-or-nothing.
///
/// [`AtomicSet::add`] writes a file's full content to a temporary file next to its target right
/// away; [`AtomicSet::commit`] renames all of them into place. Dropping the set without
/// committing (for example after an error from `add`) deletes the temporary files and leaves the
/// targets untouched.
///
/// ```no_run
/// # fn main() -> tuvcast::Result<()> {
/// let mut set = tuvcast::io::AtomicSet::new();
/// set.add_bytes("out/a.txt", b"first")?;
/// set.add("out/b.txt", |w| w.write_all(b"second"))?;
/// let written = set.commit()?; // both or neither
/// # Ok(()) }
/// ```
#[derive(Default)]
pub struct AtomicSet {
    pending: Vec<Pending>,
    /// Test hook: make the rename of the file with this index fail.
    #[cfg(test)]
    fail_rename_at: Option<usize>,
}

impl std::fmt::Debug for AtomicSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicSet")
            .field(
                "targets",
                &self.pending.iter().map(|p| &p.target).collect::<Vec<_>>(),
            )
            .finish()
    }
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

fn temp_builder_for<'a>(prefix: &'a str) -> tempfile::Builder<'a, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // Like File::create: 0666 less the umask (NamedTempFile's default would be 0600).
        b.permissions(fs::Permissions::from_mode(0o666));
    }
    b
}

fn temp_prefix(target: &Path) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.")
}

fn check_target(target: &Path) -> Result<()> {
    if target.file_name().is_none() {
        return Err(Error::output(target, "the path does not name a file"));
    }
    match fs::symlink_metadata(target) {
        Ok(m) if m.is_dir() => Err(Error::output(target, "the path is a directory")),
        _ => Ok(()),
    }
}

impl AtomicSet {
    /// An empty set.
    pub fn new() -> AtomicSet {
        AtomicSet::default()
    }

    /// Number of files added so far.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// Whether no file was added yet.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    /// The target paths added so far, in order.
    pub fn targets(&self) -> impl Iterator<Item = &Path> {
        self.pending.iter().map(|p| p.target.as_path())
    }

    /// Writes one file of the set: `write` gets a (buffered) writer onto a temporary file in the
    /// target's folder, which must exist. The target is not touched until [`Self::commit`].
    ///
    /// Fails (and writes nothing) if the target is already in the set, is a directory, or its
    /// folder is missing, or if `write` fails; its error becomes [`Error::Output`] naming the
    /// target.
    pub fn add<P, F, E>(&mut self, path: P, write: F) -> Result<()>
    where
        P: Into<PathBuf>,
        F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
        E: std::fmt::Display,
    {
        let target: PathBuf = path.into();
        if self.pending.iter().any(|p| p.target == target) {
            return Err(Error::InvalidArgument(format!(
                "{} is written twice in one set",
                target.display()
            )));
        }
        check_target(&target)?;
        let temp = write_temp(&target, write)?;
        self.pending.push(Pending { target, temp });
        Ok(())
    }

    /// [`Self::add`] for many files at once, their `write`s run in parallel (rayon), each onto
    /// its own temporary file; the files join the set in the order given, so what
    /// [`Self::commit`] returns, and every file's content, do not depend on the scheduling.
    /// If any fails, none joins the set and the error is the first one in that order.
    pub fn add_parallel<F, E>(&mut self, files: Vec<(PathBuf, F)>) -> Result<()>
    where
        F: FnOnce(&mut dyn Write) -> std::result::Result<(), E> + Send,
        E: std::fmt::Display,
    {
        for (i, (target, _)) in files.iter().enumerate() {
            let twice = files[..i].iter().any(|(t, _)| t == target)
                || self.pending.iter().any(|p| &p.target == target);
            if twice {
                return Err(Error::InvalidArgument(format!(
                    "{} is written twice in one set",
                    target.display()
                )));
            }
            check_target(target)?;
        }
        let one = |(target, write): (PathBuf, F)| {
            write_temp(&target, write).map(|temp| Pending { target, temp })
        };
        // One thread per file, not rayon's one per core: a writer spends part of its time
        // blocked in the kernel (the page-cache copy, the fsync), and a thread of its own lets
        // another file's encoder use the core meanwhile (a 2048×1536 render folder on this
        // 2-core machine: 612–667 ms against 707 ms on rayon's pool, medians of 5).
        let written: Vec<Result<Pending>> = std::thread::scope(|s| {
            let handles: Vec<_> = files.into_iter().map(|f| s.spawn(move || one(f))).collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect()
        });
        let written = written.into_iter().collect::<Result<Vec<_>>>()?;
        self.pending.extend(written);
        Ok(())
    }

    /// [`Self::add`] with content already in memory.
    pub fn add_bytes(&mut self, path: impl Into<PathBuf>, bytes: &[u8]) -> Result<()> {
        self.add(path, |w| w.write_all(bytes))
    }

    /// Renames every file of the set into place and returns their paths, in the order added.
    ///
    /// If a rename fails, the targets already replaced are restored, so on error every target
    /// holds what it held before; the temporary files are removed in every case.
    pub fn commit(self) -> Result<Vec<PathBuf>> {
        #[cfg(test)]
        let fail_at = self.fail_rename_at;
        #[cfg(not(test))]
        let fail_at: Option<usize> = None;

        // Phase 1: re-check the targets and keep a backup of each existing one.
        let mut backups: Vec<Option<tempfile::TempPath>> = Vec::with_capacity(self.pending.len());
        for p in &self.pending {
            check_target(&p.target)?;
            backups.push(backup(&p.target)?);
        }

        // Phase 2: rename; on a failure, undo the renames done so far.
        let mut done: Vec<PathBuf> = Vec::with_capacity(self.pending.len());
        for (i, p) in self.pending.into_iter().enumerate() {
            let result = if fail_at == Some(i) {
                Err(std::io::Error::other("injected rename failure"))
            } else {
                p.temp.persist(&p.target).map(|_| ()).map_err(|e| e.error)
            };
            if let Err(e) = result {
                let mut restore_errors = Vec::new();
                for (j, target) in done.iter().enumerate() {
                    let r = match backups[j].take() {
                        Some(b) => b.persist(target).map_err(|e| e.error),
                        None => fs::remove_file(target),
                    };
                    if let Err(re) = r {
                        restore_errors.push(format!("{}: {re}", target.display()));
                    }
                }
                let reason = if restore_errors.is_empty() {
                    format!("{e}; no file of the set was replaced")
                } else {
                    format!(
                        "{e}; restoring the files already replaced failed too: {}",
                        restore_errors.join(", ")
                    )
                };
                return Err(Error::output(&p.target, reason));
            }
            done.push(p.target);
        }
        // Backups are deleted as they drop: in parallel, for the last link of each replaced
        // file goes with its backup, and the kernel frees its pages then (writing a 2048×1536
        // render folder over an earlier one took 594 ms against 421 ms into an empty folder,
        // medians of 5, before this was parallel).
        {
            use rayon::prelude::*;
            backups.into_par_iter().for_each(drop);
        }
        sync_dirs(done.iter().map(|p| parent_dir(p)));
        Ok(done)
    }
}

/// A hard link (or, where links are refused, a copy) of an existing `target` next to it, deleted
/// when dropped.
fn backup(target: &Path) -> Result<Option<tempfile::TempPath>> {
    if fs::symlink_metadata(target).is_err() {
        return Ok(None);
    }
    let prefix = format!("{}bak.", temp_prefix(target));
    let b = temp_builder_for(&prefix);
    let dir = parent_dir(target);
    let made = b
        .make_in(dir, |p| fs::hard_link(target, p))
        .or_else(|_| b.make_in(dir, |p| fs::copy(target, p).map(|_| ())))
        .map_err(|e| Error::output(target, format!("cannot back up the previous file: {e}")))?;
    Ok(Some(made.into_temp_path()))
}

fn write_temp<F, E>(target: &Path, write: F) -> Result<tempfile::NamedTempFile>
where
    F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
    E: std::fmt::Display,
{
    let dir = parent_dir(target);
    let prefix = temp_prefix(target);
    let mut temp = temp_builder_for(&prefix).tempfile_in(dir).map_err(|e| {
        Error::output(
            target,
            format!("cannot create a file in {}: {e}", dir.display()),
        )
    })?;
    {
        let mut w = BufWriter::new(temp.as_file_mut());
        write(&mut w).map_err(|e| Error::output(target, e))?;
        w.flush().map_err(|e| Error::output(target, e))?;
    }
    temp.as_file()
        .sync_all()
        .map_err(|e| Error::output(target, e))?;
    Ok(temp)
}

fn sync_dirs<'a>(dirs: impl Iterator<Item = &'a Path>) {
    #[cfg(unix)]
    {
        let mut seen: Vec<&Path> = Vec::new();
        for d in dirs {
            if !seen.contains(&d) {
                seen.push(d);
                // Best effort: the renames are done; this only makes them durable sooner.
                if let Ok(f) = fs::File::open(d) {
                    let _ = f.sync_all();
                }
            }
        }
    }
    #[cfg(not(unix))]
    let _ = dirs;
}

/// Writes one file atomically: `write` fills a temporary file next to `path`, which is renamed
/// over `path` only if `write` succeeded. On error the previous file at `path` is intact.
pub fn write_atomic<F, E>(path: impl AsRef<Path>, write: F) -> Result<PathBuf>
where
    F: FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
    E: std::fmt::Display,
{
    let mut set = AtomicSet::new();
    set.add(path.as_ref(), write)?;
    Ok(set.commit()?.remove(0))
}

/// The names in `dir`, sorted (tests: what a write left behind).
#[cfg(test)]
pub(crate) fn file_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_replaces_and_keeps_on_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, |w| w.write_all(b"one")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"one");
        write_atomic(&p, |w| w.write_all(b"two")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        let e = write_atomic(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("disk on fire") && e.to_string().contains("a.txt"));
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(file_names(dir.path()), vec!["a.txt"]);
    }

    /// Writes a first version of three files and returns their content.
    fn first_version(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
        let files: Vec<(PathBuf, Vec<u8>)> = ["a.bin", "b.bin", "c.bin"]
            .iter()
            .map(|n| (dir.join(n), format!("old {n}").into_bytes()))
            .collect();
        let mut set = AtomicSet::new();
        for (p, b) in &files {
            set.add_bytes(p, b).unwrap();
        }
        set.commit().unwrap();
        files
    }

    fn assert_intact(dir: &Path, files: &[(PathBuf, Vec<u8>)], extra: &[&str]) {
        for (p, b) in files {
            assert_eq!(&fs::read(p).unwrap(), b, "{} changed", p.display());
        }
        let mut want: Vec<String> = files
            .iter()
            .map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned())
            .chain(extra.iter().map(|s| s.to_string()))
            .collect();
        want.sort();
        assert_eq!(file_names(dir), want, "temporary files left behind");
    }

    #[test]
    fn failing_writer_leaves_earlier_files_intact() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        let e = set
            .add(&files[2].0, |w: &mut dyn Write| {
                w.write_all(b"half of c")?;
                Err::<(), _>(std::io::Error::other("encoder failed"))
            })
            .unwrap_err();
        assert!(e.to_string().contains("c.bin"), "{e}");
        drop(set);
        assert_intact(dir.path(), &files, &[]);
    }

    #[test]
    fn directory_in_the_way_leaves_earlier_files_intact() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let blocker = dir.path().join("d.bin");
        fs::create_dir(&blocker).unwrap();
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        let e = set.add_bytes(&blocker, b"new d").unwrap_err();
        assert!(matches!(e, Error::Output { .. }), "{e}");
        drop(set);
        assert_intact(dir.path(), &files, &["d.bin"]);

        // The directory appears only after the file was added: caught at commit, before any
        // rename.
        let late = dir.path().join("e.bin");
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&late, b"new e").unwrap();
        fs::create_dir(&late).unwrap();
        assert!(set.commit().is_err());
        assert_intact(dir.path(), &files, &["d.bin", "e.bin"]);
    }

    #[test]
    fn failed_rename_midway_restores_replaced_files() {
        let dir = tempfile::tempdir().unwrap();
        let files = first_version(dir.path());
        let new_file = dir.path().join("new.bin");
        let mut set = AtomicSet::new();
        set.add_bytes(&files[0].0, b"new a").unwrap();
        set.add_bytes(&new_file, b"brand new").unwrap();
        set.add_bytes(&files[1].0, b"new b").unwrap();
        set.add_bytes(&files[2].0, b"new c").unwrap();
        set.fail_rename_at = Some(3);
        let e = set.commit().unwrap_err();
        assert!(e.to_string().contains("c.bin"), "{e}");
        assert!(
            e.to_string().contains("no file of the set was replaced"),
            "{e}"
        );
        // a and b were renamed and restored; new.bin was created and removed again.
        assert_intact(dir.path(), &files, &[]);
    }

    #[test]
    fn same_target_twice_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut set = AtomicSet::new();
        set.add_bytes(dir.path().join("x"), b"1").unwrap();
        assert!(set.add_bytes(dir.path().join("x"), b"2").is_err());
    }

    #[cfg(unix)]
    #[test]
    fn written_files_are_not_private() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = write_atomic(dir.path().join("p"), |w| w.write_all(b"x")).unwrap();
        let mode = fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = dir.path().join("plain");
        fs::File::create(&plain).unwrap();
        let want = fs::metadata(plain).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, want, "mode {mode:o}, File::create gives {want:o}");
    }
}
