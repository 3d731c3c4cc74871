//! External buffer URIs → paths that stay inside the model's folder: no absolute paths, no
//! `..`, no URL schemes, no symbolic link that leads out. A file must not make tuvcast read
//! outside its folder.

use std::path::{Component, Path, PathBuf};

/// Resolves an external URI relative to the model's folder. Refuses absolute paths, `..`
/// escapes and URL schemes other than `data:` (handled by the caller), so a file cannot make
/// tuvcast read outside its folder.
pub(super) fn resolve(base: Option<&Path>, uri: &str) -> Result<PathBuf, String> {
    let base = base.ok_or("external buffers are not allowed when loading from memory")?;
    if let Some(colon) = uri.find(':') {
        if !uri[..colon].contains('/') {
            return Err(format!(
                "URI scheme {:?} is not allowed (only relative paths and data: URIs)",
                &uri[..colon]
            ));
        }
    }
    let decoded = percent_decode(uri)?;
    let rel = Path::new(&decoded);
    for c in rel.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err("'..' in a URI is not allowed".into()),
            Component::RootDir | Component::Prefix(_) => {
                return Err("absolute paths are not allowed".into())
            }
        }
    }
    if decoded.contains('\\') {
        return Err("backslashes are not allowed in URIs".into());
    }
    Ok(base.join(rel))
}

/// Resolves symbolic links in `path` and checks that the file it names is still inside `base`
/// (both canonicalised, so a model folder reached through a link is fine). A link inside the
/// model folder that points elsewhere (say, one unpacked from a hostile archive) is refused,
/// like a `..` in the URI.
pub(super) fn stay_inside(base: &Path, path: &Path) -> Result<PathBuf, String> {
    let base = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    let real =
        std::fs::canonicalize(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let root = std::fs::canonicalize(base)
        .map_err(|e| format!("cannot resolve the model folder {}: {e}", base.display()))?;
    if !real.starts_with(&root) {
        return Err(format!(
            "{} resolves (through a symbolic link) to {}, outside the model folder {}",
            path.display(),
            real.display(),
            root.display()
        ));
    }
    Ok(real)
}

fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape in URI {s:?}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).map_err(|_| "URI is not UTF-8".to_string())?;
    if s.contains('\0') {
        return Err("NUL in URI".into());
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_cannot_escape_the_model_folder() {
        let base = Path::new("/models/x");
        assert_eq!(
            resolve(Some(base), "a%20b.bin").unwrap(),
            base.join("a b.bin")
        );
        assert!(resolve(Some(base), "../secret.bin").is_err());
        assert!(resolve(Some(base), "sub/../../secret.bin").is_err());
        assert!(resolve(Some(base), "/etc/passwd").is_err());
        assert!(resolve(Some(base), "http://example.invalid/a.bin").is_err());
        assert!(resolve(Some(base), "file:///etc/passwd").is_err());
        assert!(resolve(None, "a.bin").is_err());
    }
}
