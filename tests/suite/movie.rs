//! The movie of an impact: a GIF of at least 30 frames of the promised size, ending on the final
//! state; a path that cannot be written gets one sentence that says the write failed.

use crate::common;

use common::tiny;
use restitution::model::impact::{run_impact_with, RunOptions};
use restitution::plot::movie::{MOVIE_FRAMES, MOVIE_SIZE};
use restitution::record::{run_recorded, Recording};

#[test]
fn a_movie_is_a_gif_of_at_least_30_frames() {
    let params = tiny();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("impact.gif");
    let recording = Recording {
        movie: Some(path.clone()),
        ..Recording::default()
    };
    let (outcome, _, recorded) =
        run_recorded(&params, 1.0, 2, RunOptions::default(), &recording).unwrap();
    let (mut plain, _) = run_impact_with(&params, 1.0, 2, RunOptions::default()).unwrap();
    plain.wall_seconds = outcome.wall_seconds;
    assert_eq!(plain, outcome, "the movie changed the run");

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options
        .read_info(std::fs::File::open(&path).unwrap())
        .unwrap();
    assert_eq!(
        (decoder.width() as u32, decoder.height() as u32),
        MOVIE_SIZE
    );
    let mut frames = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert!(frames >= 30, "{frames} frames");
    // Evenly spaced states (between MOVIE_FRAMES and twice as many) and the final one.
    assert!((MOVIE_FRAMES..=2 * MOVIE_FRAMES).contains(&frames));
    assert_eq!(recorded.movie_frames, Some(frames));
}

#[test]
fn an_unwritable_movie_says_the_write_failed() {
    common::assert_one_line_failure(
        &["impact", "--psi", "1", "--movie", "/no/such/dir/m.gif"],
        "cannot write the movie /no/such/dir/m.gif",
    );
}
