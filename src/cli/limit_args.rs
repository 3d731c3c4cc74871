//! Resource-limit options shared by `render` and `info` (see [`tuvcast::Limits`]).

use clap::Args;
use tuvcast::Limits;

#[derive(Args, Debug, Clone, Default)]
pub struct LimitArgs {
    /// Refuse scenes holding more triangles than this, each mesh once however often it is drawn,
    /// and the flattened form (--accel flat) drawing more, counting instances (K/M/G suffixes
    /// are powers of 1024) [default: 50000000].
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub max_triangles: Option<u64>,
    /// Refuse scenes drawing more triangles than this, counting instances: what the triangle
    /// ids count in (u32, with 4294967295 for a miss). Instances cost no geometry memory under
    /// two-level acceleration (K/M/G suffixes) [default: 4294967294].
    #[arg(long, value_name = "N", value_parser = parse_count)]
    pub max_drawn_triangles: Option<u64>,
    /// Refuse files whose buffers (GLB chunk, data URIs, .bin files) total more bytes than this;
    /// K/M/G suffixes are powers of 1024 [default: 4G].
    #[arg(long, value_name = "BYTES", value_parser = parse_count)]
    pub max_buffer_bytes: Option<u64>,
    /// Refuse .gltf/.glb files larger than this (K/M/G suffixes) [default: 2G].
    #[arg(long, value_name = "BYTES", value_parser = parse_count)]
    pub max_file_bytes: Option<u64>,
}

impl LimitArgs {
    pub fn limits(&self) -> Limits {
        let d = Limits::default();
        d.with_max_triangles(self.max_triangles.unwrap_or(d.max_triangles))
            .with_max_drawn_triangles(self.max_drawn_triangles.unwrap_or(d.max_drawn_triangles))
            .with_max_buffer_bytes(self.max_buffer_bytes.unwrap_or(d.max_buffer_bytes))
            .with_max_file_bytes(self.max_file_bytes.unwrap_or(d.max_file_bytes))
    }
}

/// Parses "123", "64K", "512M", "4G" (powers of 1024 for K/M/G/T).
pub fn parse_count(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, mul) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let mul: u64 = match c.to_ascii_uppercase() {
                'K' => 1 << 10,
                'M' => 1 << 20,
                'G' => 1 << 30,
                'T' => 1 << 40,
                _ => return Err(format!("{s:?}: unknown suffix {c:?} (use K, M, G or T)")),
            };
            (&t[..i], mul)
        }
        _ => (t, 1),
    };
    let n: u64 = num.parse().map_err(|e| format!("{s:?}: {e}"))?;
    n.checked_mul(mul)
        .ok_or_else(|| format!("{s:?} is too large"))
}
