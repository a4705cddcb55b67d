//! C17 on any run directory: `cargo run --release --example mechanism -- <run dir> <out dir> [ν]`
//! judges the measured tilt of the wall against eq. (5), prints the REPRODUCTION.md section and
//! draws `fig_alpha.{svg,png}` into the output directory (ν defaults to the ledger's).

use restitution::claims::evidence::ClaimInputs;
use restitution::claims::mechanism::{ledger_claim, rotated_normal};
use restitution::ensemble::stored::Run;
use restitution::report::mechanism::{about, draw, evaluate, markdown};
use std::path::{Path, PathBuf};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(dir), Some(out)) = (args.first(), args.get(1)) else {
        eprintln!("usage: mechanism <run dir> <out dir> [nu]");
        std::process::exit(2);
    };
    let nu = args.get(2).map(|s| {
        s.parse::<f64>().unwrap_or_else(|_| {
            eprintln!("ν must be a number, not {s}");
            std::process::exit(2);
        })
    });
    if !Run::exists(Path::new(dir)) {
        eprintln!("{dir} holds no run");
        std::process::exit(1);
    }
    let run = Run::read(Path::new(dir)).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1);
    });
    match evaluate(&run, nu).and_then(|m| {
        let files = draw(&m, &about(&run.spec), &PathBuf::from(out))?;
        Ok((m, files))
    }) {
        Ok((m, files)) => {
            let claim = ledger_claim().expect("the ledger has C17");
            let inputs = ClaimInputs {
                alpha: Some(m.rows.clone()),
                ..ClaimInputs::default()
            };
            let c17 = rotated_normal(&claim, &inputs).unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(1);
            });
            print!("{}", markdown(&m, &c17));
            for f in files {
                eprintln!("wrote {}", f.display());
            }
        }
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}
