//! Pictures are drawn with the bundled font (no system font needed): the collision picture of a
//! tiny impact and the figures with a theory curve read from CSV.

use crate::common;

use common::tiny;
use restitution::model::impact::{run_impact_with, RunOptions};
use restitution::plot::{collision_picture, read_theory};

#[test]
fn collision_picture_is_a_png_and_an_svg() {
    let params = tiny();
    let (outcome, snap) = run_impact_with(
        &params,
        1.0,
        2,
        RunOptions {
            keep_snapshot: true,
        },
    )
    .unwrap();
    let snap = snap.expect("a snapshot at maximum compression");
    assert_eq!(snap.x.len(), outcome.points);
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("impact.png");
    let svg = dir.path().join("impact.svg");
    collision_picture(&params, 1.0, 2, &outcome, Some(&snap), &png).unwrap();
    collision_picture(&params, 1.0, 2, &outcome, Some(&snap), &svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("maximum compression"));
    assert!(collision_picture(&params, 1.0, 2, &outcome, None, &png).is_err());
}

#[test]
fn theory_csv_is_read_by_column_name_with_empty_cells() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curves.csv");
    std::fs::write(
        &path,
        "mu_theory,psi1,e_theory\n0.1,2,0.95\n,0,0.9\n0.2,4,\n",
    )
    .unwrap();
    let t = read_theory(&path).unwrap();
    assert_eq!(t.len(), 3);
    assert_eq!((t[0].psi1, t[0].e), (0.0, 0.9));
    assert!(t[0].mu.is_nan() && t[2].e.is_nan());
    std::fs::write(&path, "psi,e\n1,2\n").unwrap();
    assert!(read_theory(&path).is_err());
}
