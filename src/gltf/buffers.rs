//! Buffer bytes, each read on first use from where its URI says: the GLB binary chunk, a
//! base64 data URI or a file beside the model. The bytes read count against
//! [`Limits::max_buffer_bytes`](super::Limits::max_buffer_bytes) before they are read.

use std::path::Path;

use base64::Engine as _;

use super::{uri, Loader};
use crate::error::{Error, Result};

impl Loader<'_> {
    /// Loads a buffer on first use, so buffers that the scene never reads are never touched.
    pub(super) fn buffer(&mut self, bi: usize) -> Result<&[u8]> {
        if !self.buffers.contains_key(&bi) {
            let data = self.fetch_buffer(bi)?;
            self.buffers.insert(bi, data);
        }
        Ok(&self.buffers[&bi])
    }

    fn fetch_buffer(&mut self, bi: usize) -> Result<Vec<u8>> {
        let b = self
            .root
            .buffers
            .get(bi)
            .ok_or_else(|| self.bad(format!("buffer {bi} does not exist")))?;
        let declared = b.byte_length.0;
        let uri = b.uri.clone().unwrap_or_default();
        let err = |reason: String| Error::Buffer {
            path: self.name.to_path_buf(),
            index: bi,
            uri: if uri.len() > 80 {
                format!(
                    "{}…",
                    &uri[..uri.char_indices().nth(60).map_or(uri.len(), |c| c.0)]
                )
            } else {
                uri.clone()
            },
            reason,
        };
        self.within(
            &format!("buffer {bi} byteLength (with the buffers before it)"),
            self.buffer_bytes.saturating_add(declared),
            self.limits.max_buffer_bytes,
        )?;
        let data = match &b.uri {
            None => {
                let blob = self
                    .blob
                    .ok_or_else(|| err("no URI, and the file has no GLB binary chunk".into()))?;
                if bi != 0 {
                    return Err(err("only buffer 0 may refer to the GLB binary chunk".into()));
                }
                blob.to_vec()
            }
            Some(u) if u.starts_with("data:") => {
                let (head, payload) = u
                    .split_once(',')
                    .ok_or_else(|| err("data URI has no ','".into()))?;
                if !head.ends_with(";base64") {
                    return Err(err("only base64 data URIs are supported".into()));
                }
                self.within(
                    &format!("buffer {bi} data URI size"),
                    payload.len() as u64 / 4 * 3,
                    self.limits.max_buffer_bytes,
                )?;
                base64::engine::general_purpose::STANDARD
                    .decode(payload.trim_end())
                    .map_err(|e| err(format!("bad base64: {e}")))?
            }
            Some(u) => {
                let path = uri::resolve(self.base_dir, u).map_err(err)?;
                let path = uri::stay_inside(self.base_dir.unwrap_or(Path::new(".")), &path)
                    .map_err(err)?;
                let meta = std::fs::metadata(&path)
                    .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?;
                self.within(
                    &format!("buffer {bi} file size (with the buffers before it)"),
                    self.buffer_bytes.saturating_add(meta.len().max(declared)),
                    self.limits.max_buffer_bytes,
                )?;
                if !meta.is_file() {
                    return Err(err(format!("{} is not a regular file", path.display())));
                }
                std::fs::read(&path)
                    .map_err(|e| err(format!("cannot read {}: {e}", path.display())))?
            }
        };
        if (data.len() as u64) < declared {
            return Err(err(format!(
                "has {} bytes, but byteLength says {declared}",
                data.len()
            )));
        }
        // Count what was read, which may be more than declared.
        self.buffer_bytes = self
            .buffer_bytes
            .saturating_add((data.len() as u64).max(declared));
        Ok(data)
    }
}
