//! The diff end to end: folders written by [`crate::io::write_frame`], single files and frames
//! in memory, compared under the rules of [`crate::diff`].

use super::compare::compare_float;
use super::*;
use crate::frame::MISS_ID;
use crate::io::{self, encode_npy, write_frame};
use std::fs;
use std::path::PathBuf;

fn frame() -> Frame {
    let mut f = Frame::empty(4, 3);
    for i in 0..12 {
        if i == 5 {
            continue;
        }
        f.t[i] = 2.0 + i as f32 * 0.1;
        f.z[i] = 1.5 + i as f32 * 0.1;
        f.uv[i] = [0.25, 0.5 - i as f32 * 0.01];
        f.ids[i] = i as u32 + 10;
    }
    f
}

fn dirs(e: &Frame, a: &Frame) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let (ed, ad) = (root.path().join("exp"), root.path().join("act"));
    write_frame(&ed, e, &serde_json::json!({"side": "e"})).unwrap();
    write_frame(&ad, a, &serde_json::json!({"side": "a"})).unwrap();
    (root, ed, ad)
}

fn chan<'a>(r: &'a DiffReport, file: &str, ch: &str) -> &'a ChannelDiff {
    r.files
        .iter()
        .find(|f| f.name == file)
        .unwrap_or_else(|| panic!("{file} not compared"))
        .channels
        .iter()
        .find(|c| c.channel == ch)
        .unwrap_or_else(|| panic!("{file} has no channel {ch}"))
}

/// The default tolerances with one change.
fn with(change: impl FnOnce(&mut Tolerances)) -> Tolerances {
    let mut t = Tolerances::default();
    change(&mut t);
    t
}

#[test]
fn identical_folders_match() {
    let f = frame();
    let (_root, e, a) = dirs(&f, &f);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert!(r.is_match(), "{}", r.summary());
    assert_eq!(r.files.len(), DIFF_FILES.len());
    assert!(r.summary().starts_with("MATCH"));
    let t = chan(&r, "t.npy", "t");
    assert_eq!((t.pixels, t.mismatches, t.max_abs), (12, 0, Some(0.0)));
    assert_eq!(chan(&r, "depth.exr", "Z").mismatches, 0);
    assert_eq!(chan(&r, "uv.npy", "v").mismatches, 0);
    assert_eq!(chan(&r, "ids.png", "G").mismatches, 0);
}

#[test]
fn float_within_abs_or_rel_tolerance_matches() {
    let f = frame();
    let mut g = f.clone();
    g.t[0] += 5e-6; // within abs 1e-5
    g.z[0] *= 1.0 + 0.5e-5; // within rel
    let (_root, e, a) = dirs(&f, &g);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert!(r.is_match(), "{}", r.summary());
    let t = chan(&r, "t.npy", "t");
    assert_eq!(t.max_abs_at, Some(Pixel { col: 0, row: 0 }));
    assert!(t.max_abs.unwrap() > 4e-6);

    // A big value: abs tolerance fails, rel tolerance saves it.
    let e1 = [1000.0f32];
    let a1 = [1000.005f32];
    let mut sev = [0f32];
    let acc = compare_float(&e1, &a1, None, &Tolerances::default(), &mut sev);
    assert_eq!(acc.value, 0);
    assert!(sev[0] > 0.0 && sev[0] <= 1.0);
}

#[test]
fn float_beyond_tolerance_fails_and_locates() {
    let f = frame();
    let mut g = f.clone();
    g.t[4 * 2 + 3] += 0.01; // (col 3, row 2)
    let (_root, e, a) = dirs(&f, &g);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert!(!r.is_match());
    let t = chan(&r, "t.npy", "t");
    assert!(!t.pass);
    assert_eq!(t.value_mismatches, 1);
    assert_eq!(t.max_abs_at, Some(Pixel { col: 3, row: 2 }));
    assert_eq!(t.first_mismatch_at, Some(Pixel { col: 3, row: 2 }));
    assert!((t.max_abs.unwrap() - 0.01).abs() < 1e-4);
    let rel = t.max_rel.unwrap();
    assert!((rel - 0.01 / 3.1).abs() < 1e-4, "{rel}");
    assert!(!chan(&r, "depth.exr", "T").pass);
    assert!(chan(&r, "depth.exr", "Z").pass);
    assert!(chan(&r, "z.npy", "z").pass);
    let s = r.summary();
    assert!(
        s.starts_with("MISMATCH") && s.contains("FAIL t.npy [t]") && s.contains("(3,2)"),
        "{s}"
    );
    // A loose tolerance accepts it.
    let loose = with(|t| t.max_abs = 0.02);
    assert!(diff_paths(&e, &a, &loose).unwrap().is_match());
}

#[test]
fn silhouette_allowance_by_count_and_fraction() {
    let f = frame();
    let mut g = f.clone();
    // Pixel 5 becomes a hit, pixel 0 a miss: two silhouette pixels.
    g.t[5] = 2.5;
    g.z[5] = 2.0;
    g.uv[5] = [0.3, 0.3];
    g.ids[5] = 15;
    g.t[0] = f32::INFINITY;
    g.z[0] = f32::INFINITY;
    g.uv[0] = [0.0, 0.0];
    g.ids[0] = MISS_ID;
    let (_root, e, a) = dirs(&f, &g);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert!(!r.is_match());
    let t = chan(&r, "t.npy", "t");
    assert_eq!(
        (t.silhouette_mismatches, t.value_mismatches, t.pass),
        (2, 0, false)
    );
    let u = chan(&r, "uv.npy", "u");
    assert_eq!((u.silhouette_mismatches, u.value_mismatches), (2, 0));
    let ids = chan(&r, "ids.npy", "ids");
    assert_eq!((ids.mismatches, ids.silhouette_mismatches), (2, 2));
    assert_eq!(chan(&r, "mask.npy", "mask").mismatches, 2);
    assert_eq!(chan(&r, "bary.exr", "U").silhouette_mismatches, 2);

    let by_count = with(|t| t.max_mismatched_ids = 2);
    let r = diff_paths(&e, &a, &by_count).unwrap();
    assert!(r.is_match(), "{}", r.summary());
    // depth.png is renormalised (the nearest hit went away): it fails, but only advises.
    let dp = r.files.iter().find(|f| f.name == "depth.png").unwrap();
    assert!(!dp.pass && dp.advisory);
    assert!(r.summary().contains("warn depth.png"), "{}", r.summary());
    // 2 of 12 pixels: a fraction of 0.17 allows floor(2.04) = 2.
    let by_fraction = with(|t| t.max_mismatched_fraction = 0.17);
    assert!(diff_paths(&e, &a, &by_fraction).unwrap().is_match());
    let too_small = with(|t| t.max_mismatched_fraction = 0.16);
    assert!(!diff_paths(&e, &a, &too_small).unwrap().is_match());
}

#[test]
fn id_swap_is_a_mismatch_under_allowance() {
    let f = frame();
    let mut g = f.clone();
    g.ids[1] = 99;
    let (_root, e, a) = dirs(&f, &g);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    let ids = chan(&r, "ids.npy", "ids");
    assert_eq!(
        (ids.mismatches, ids.value_mismatches, ids.pass),
        (1, 1, false)
    );
    assert_eq!(ids.max_abs, None);
    assert_eq!(ids.first_mismatch_at, Some(Pixel { col: 1, row: 0 }));
    // The preview differs in colour: a mismatch under the same allowance.
    assert!(!r.files.iter().find(|f| f.name == "ids.png").unwrap().pass);
    let ok = with(|t| t.max_mismatched_ids = 1);
    assert!(diff_paths(&e, &a, &ok).unwrap().is_match());
}

#[test]
fn single_files() {
    let root = tempfile::tempdir().unwrap();
    let (e, a) = (root.path().join("e.npy"), root.path().join("a.npy"));
    fs::write(
        &e,
        encode_npy(&[2, 3], &[1f32, 2., 3., 4., 5., 6.]).unwrap(),
    )
    .unwrap();
    fs::write(
        &a,
        encode_npy(&[2, 3], &[1f32, 2., 3., 4., 5., 6.5]).unwrap(),
    )
    .unwrap();
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert_eq!(r.files.len(), 1);
    assert_eq!(r.files[0].name, "e.npy");
    assert_eq!(r.files[0].channels[0].channel, "e");
    assert_eq!(
        r.files[0].channels[0].max_abs_at,
        Some(Pixel { col: 2, row: 1 })
    );
    assert!(!r.is_match());
    assert!(diff_paths(&e, &e, &Tolerances::default())
        .unwrap()
        .is_match());

    // EXR and PNG single files.
    let f = frame();
    let (_r2, ed, ad) = dirs(&f, &f);
    for name in ["depth.exr", "bary.png"] {
        let r = diff_paths(&ed.join(name), &ad.join(name), &Tolerances::default()).unwrap();
        assert!(r.is_match(), "{name}");
    }
}

#[test]
fn size_dtype_and_missing_are_errors_naming_both() {
    let root = tempfile::tempdir().unwrap();
    let p = |n: &str| root.path().join(n);
    fs::write(p("e.npy"), encode_npy(&[2, 3], &[0f32; 6]).unwrap()).unwrap();
    fs::write(p("wide.npy"), encode_npy(&[2, 4], &[0f32; 8]).unwrap()).unwrap();
    fs::write(p("ints.npy"), encode_npy(&[2, 3], &[0u32; 6]).unwrap()).unwrap();
    fs::write(p("e.png"), io::encode_png_luma16(3, 2, &[0; 6]).unwrap()).unwrap();
    let tol = Tolerances::default();
    for (other, what) in [
        ("wide.npy", "size"),
        ("ints.npy", "data type"),
        ("e.png", ".npy"),
        ("missing.npy", "missing"),
    ] {
        let err = diff_paths(&p("e.npy"), &p(other), &tol).unwrap_err();
        assert!(matches!(err, Error::Incomparable { .. }), "{err}");
        let msg = err.to_string();
        assert!(
            msg.contains("e.npy") && msg.contains(other) && msg.contains(what),
            "{msg}"
        );
    }
    let err = diff_paths(&p("nope.npy"), &p("e.npy"), &tol).unwrap_err();
    assert!(matches!(err, Error::Io { .. }) && err.to_string().contains("nope.npy"));

    // Folder mode: a file missing on the actual side.
    let f = frame();
    let (_r, ed, ad) = dirs(&f, &f);
    fs::remove_file(ad.join("bary.exr")).unwrap();
    let msg = diff_paths(&ed, &ad, &tol).unwrap_err().to_string();
    assert!(
        msg.contains("exp/bary.exr") && msg.contains("act/bary.exr"),
        "{msg}"
    );
    // Folder vs file.
    assert!(diff_paths(&ed, &p("e.npy"), &tol).is_err());
    // An empty expected folder.
    fs::create_dir(p("empty")).unwrap();
    assert!(diff_paths(&p("empty"), &ad, &tol)
        .unwrap_err()
        .to_string()
        .contains("none of the files"));
}

#[test]
fn only_files_present_in_expected_are_compared() {
    let f = frame();
    let (_root, e, a) = dirs(&f, &f);
    for n in ["z.npy", "depth.png", "bary.exr", "render.json"] {
        fs::remove_file(e.join(n)).unwrap();
    }
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert_eq!(r.files.len(), DIFF_FILES.len() - 3);
    assert!(r.files.iter().all(|f| f.name != "z.npy"));
}

#[test]
fn previews_decide_without_their_data() {
    let f = frame();
    let mut g = f.clone();
    g.t[11] += 1.0; // the farthest hit: shifts depth.png's normalisation
    let (_root, e, a) = dirs(&f, &g);
    for n in DIFF_FILES.iter().filter(|n| !n.ends_with(".png")) {
        fs::remove_file(e.join(n)).unwrap();
    }
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert_eq!(r.files.len(), 3);
    assert!(r.files.iter().all(|f| !f.advisory));
    assert!(!r.is_match());
    assert_eq!(r.failures().next().unwrap().name, "depth.png");
}

#[test]
fn diff_frames_in_memory() {
    let f = frame();
    assert!(diff_frames(&f, &f, &Tolerances::default())
        .unwrap()
        .is_match());
    let mut g = f.clone();
    g.uv[2][1] += 1e-3;
    let r = diff_frames(&f, &g, &Tolerances::default()).unwrap();
    assert!(!r.is_match());
    assert!(!chan(&r, "uv.npy", "v").pass);
    assert!(chan(&r, "uv.npy", "u").pass);
    let small = Frame::empty(2, 2);
    assert!(matches!(
        diff_frames(&f, &small, &Tolerances::default()),
        Err(Error::Incomparable { .. })
    ));
}

#[test]
fn write_report_writes_json_and_heat_maps() {
    let f = frame();
    let mut g = f.clone();
    g.t[7] = f32::NAN;
    let (root, e, a) = dirs(&f, &g);
    let r = diff_paths(&e, &a, &Tolerances::default()).unwrap();
    assert_eq!(chan(&r, "t.npy", "t").nan_pixels, 1);
    let out = root.path().join("report");
    let paths = write_report(&r, &out).unwrap();
    assert_eq!(paths[0], out.join("diff.json"));
    assert_eq!(paths.len(), 1 + r.files.len());
    let json: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("diff.json")).unwrap()).unwrap();
    assert_eq!(json["pass"], false);
    let t = json["files"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "t.npy")
        .unwrap();
    assert_eq!(t["channels"][0]["nan_pixels"], 1);
    assert_eq!(t["kind"], "float");
    assert_eq!(json["tolerances"]["max_abs"], 1e-5);
    let heat = io::read_png(&out.join("t_npy-heat.png")).unwrap();
    assert_eq!(
        (heat.width, heat.height, heat.channels, heat.bit_depth),
        (4, 3, 3, 8)
    );
    assert_eq!(&heat.data[7 * 3..7 * 3 + 3], &[255, 0, 255]);
    assert_eq!(&heat.data[0..3], &[0, 0, 0]);
    assert!(out.join("depth_exr-heat.png").is_file());
    assert!(out.join("depth_png-heat.png").is_file());
}

#[test]
fn bad_tolerances_are_refused() {
    let f = frame();
    let bad = with(|t| t.max_abs = -1.0);
    assert!(matches!(
        diff_frames(&f, &f, &bad),
        Err(Error::InvalidArgument(_))
    ));
}
