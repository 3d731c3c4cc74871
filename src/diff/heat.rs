//! Heat maps of a diff: the colour of each pixel's severity, and the maps' file names.

/// `t.npy` → `t_npy-heat.png`.
pub fn heat_map_name(file_name: &str) -> String {
    format!("{}-heat.png", file_name.replace('.', "_"))
}

/// The heat-map colour of a severity (see [`crate::diff`]).
pub fn heat_colour(s: f32) -> [u8; 3] {
    if s == 0.0 {
        [0, 0, 0]
    } else if s.is_nan() || s.is_infinite() {
        [255, 0, 255]
    } else if s <= 1.0 {
        let k = s.clamp(0.0, 1.0);
        [0, (40.0 + 120.0 * k) as u8, (90.0 + 165.0 * k) as u8]
    } else {
        let l = (s.log10() / 3.0).clamp(0.0, 1.0);
        if l < 0.5 {
            [(510.0 * l) as u8, 255, 0]
        } else {
            [255, (255.0 - 510.0 * (l - 0.5)) as u8, 0]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_colours() {
        assert_eq!(heat_colour(0.0), [0, 0, 0]);
        assert_eq!(heat_colour(f32::INFINITY), [255, 0, 255]);
        let within = heat_colour(0.5);
        assert_eq!(within[0], 0);
        assert!(within[2] > within[1]);
        assert_eq!(heat_colour(1.5)[1], 255); // greenish
        assert_eq!(heat_colour(1e6), [255, 0, 0]);
    }
}
