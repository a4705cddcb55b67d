//! The spring network of one impact, written for LAMMPS, and LAMMPS's answer read back: the
//! cross-engine check and the side-by-side speed comparison (`benches/lammps.sh`).
//!
//! Each spring of rest length l, E = k_a x²/2 + k_b x⁴/4 with x = r − l (eq. 2), is one LAMMPS
//! bond of `bond_style class2`, E = K2 (r − r0)² + K3 (r − r0)³ + K4 (r − r0)⁴, with r0 = l,
//! K2 = k_a/2, K3 = 0, K4 = k_b/4; every bond has its own type, which carries its rest length.
//! Units are LAMMPS's `lj` with m = 1 per point, lengths in R, times in R/c, energies in m c²
//! (the project's units, [`crate::model::system`]). The contact is not exported: it acts between a
//! disk surface point and the wall's surface *segments* (the distance l to the nearest ones), and
//! stock LAMMPS's pair styles act between points. A pair style of V0 exp(−a r) between surface
//! points (`buck` with C = 0, or a `table`) would make another surface: with a = 300/R and the
//! wall's surface points s ≈ 0.07 R apart, 0.02 R above the wall the repulsion midway between two
//! of them is 2 e^{−a(√(h² + s²/4) − h)} ≈ 1/170 of that above one, a corrugated wall with a
//! friction of its own. So the deck says that it has no contact.
//!
//! `network.data` (`atom_style bond`, 2D, z = 0): molecule 1 the disk, 2 the mobile wall, 3 the
//! fixed wall points; one atom type of mass 1; the positions and velocities of the system as
//! given. `in.verlet`: `fix nve` on molecules 1 and 2 only (the fixed points never move),
//! `fix enforce2d`, the time step, `-var nsteps N` (default 1000), thermo pe ke etotal unnormalised
//! at full precision, an optional trajectory dump (`-var dump_every K`), and a final dump
//! `final.dump` (id x y vx vy, sorted, `%.17g`). Run it as `cd DIR && lmp -in in.verlet`.
//!
//! Numbers are written with Rust's shortest round-trip formatting, so LAMMPS reads the very bits.

use crate::model::forces::Contact;
use crate::model::impact::{prepare, ImpactError};
use crate::model::params::ModelParams;
use crate::model::system::System;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Errors of the export and of a LAMMPS run.
#[derive(Debug, thiserror::Error)]
pub enum LammpsError {
    #[error(transparent)]
    Model(#[from] ImpactError),
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot start {program}: {source}")]
    Start {
        program: PathBuf,
        source: std::io::Error,
    },
    #[error("LAMMPS failed (status {status}) in {dir}: {tail}")]
    Failed {
        status: String,
        dir: PathBuf,
        tail: String,
    },
    #[error("cannot read LAMMPS output {path}: {reason}")]
    Output { path: PathBuf, reason: String },
}

/// Margin of the (fixed-boundary) LAMMPS box around the points, in R: the disk of an impact
/// moves ≈ 2 R in 20,000 steps, so atoms never leave it.
pub const BOX_MARGIN: f64 = 10.0;

/// Molecule ids of the three groups of points.
pub const MOLECULE_DISK: u32 = 1;
pub const MOLECULE_WALL: u32 = 2;
pub const MOLECULE_FIXED: u32 = 3;

/// What [`export`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSummary {
    pub data: PathBuf,
    pub input: PathBuf,
    pub points: usize,
    pub fixed_points: usize,
    pub bonds: usize,
}

/// The network of the impact at Ψ1 on realisation `seed` at its start ([`prepare`]), with the
/// contact removed: only the springs act, as in LAMMPS.
pub fn network(params: &ModelParams, psi1: f64, seed: u64) -> Result<System, ImpactError> {
    let (_, mut sys) = prepare(params, psi1, seed)?;
    let c = &sys.contact;
    sys.contact = Contact::new(
        Vec::new(),
        Vec::new(),
        c.decay,
        c.strength,
        c.cutoff,
        c.form,
        (-1.0, 1.0),
    );
    Ok(sys)
}

/// `restitution export-lammps`: [`network`] written by [`export`] at the model's time step, with
/// its provenance in the title line.
pub fn export_network(
    params: &ModelParams,
    psi1: f64,
    seed: u64,
    dir: &Path,
) -> Result<ExportSummary, LammpsError> {
    let sys = network(params, psi1, seed)?;
    let title = format!(
        "restitution {} export-lammps: seed {seed}, psi1 {psi1}, reading {}, dt {}",
        env!("CARGO_PKG_VERSION"),
        params.reading,
        params.time_step
    );
    export(&sys, params.time_step, &title, dir)
}

/// Molecule id of point `k` of `sys`.
pub fn molecule(sys: &System, k: usize) -> u32 {
    if k < sys.n_disk {
        MOLECULE_DISK
    } else if sys.inv_mass[k] == 0.0 {
        MOLECULE_FIXED
    } else {
        MOLECULE_WALL
    }
}

/// The text of `network.data` for the springs, positions and velocities of `sys`; `title` is
/// the first line (provenance: seed, Ψ1, reading, version).
pub fn data_file(sys: &System, title: &str) -> String {
    let n = sys.len();
    let bonds: Vec<(u32, u32, f64, f64, f64)> = [&sys.disk_springs, &sys.wall_springs]
        .iter()
        .flat_map(|set| {
            let (ka, kb) = (set.ka, set.kb);
            set.springs().map(move |(i, j, l)| (i, j, l, ka, kb))
        })
        .collect();
    let bound = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo - BOX_MARGIN, hi + BOX_MARGIN)
    };
    let ((xlo, xhi), (ylo, yhi)) = (bound(&sys.x), bound(&sys.y));
    let mut s = String::with_capacity(128 * (n + bonds.len()));
    let line = title.replace('\n', " ");
    let _ = writeln!(s, "{line}\n");
    let _ = writeln!(s, "{n} atoms\n1 atom types\n{} bonds", bonds.len());
    let _ = writeln!(s, "{} bond types\n", bonds.len());
    let _ = writeln!(
        s,
        "{xlo} {xhi} xlo xhi\n{ylo} {yhi} ylo yhi\n-0.5 0.5 zlo zhi\n"
    );
    let _ = writeln!(s, "Masses\n\n1 1\n");
    let _ = writeln!(s, "Bond Coeffs # class2\n");
    for (t, &(_, _, l, ka, kb)) in bonds.iter().enumerate() {
        let _ = writeln!(s, "{} {l} {} 0 {}", t + 1, 0.5 * ka, 0.25 * kb);
    }
    let _ = writeln!(s, "\nAtoms # bond\n");
    for k in 0..n {
        let _ = writeln!(
            s,
            "{} {} 1 {} {} 0",
            k + 1,
            molecule(sys, k),
            sys.x[k],
            sys.y[k]
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for k in 0..n {
        let _ = writeln!(s, "{} {} {} 0", k + 1, sys.vx[k], sys.vy[k]);
    }
    let _ = writeln!(s, "\nBonds\n");
    for (t, &(i, j, _, _, _)) in bonds.iter().enumerate() {
        let _ = writeln!(s, "{} {} {} {}", t + 1, t + 1, i + 1, j + 1);
    }
    s
}

/// The text of `in.verlet`: velocity Verlet (`fix nve`) at time step `dt` (R/c). Its header
/// says what the deck is: the springs without the contact, and the project's units read as
/// LAMMPS's `lj` ones.
pub fn input_file(dt: f64, title: &str) -> String {
    let line = title.replace('\n', " ");
    format!(
        "# {line}
# Run: lmp -in in.verlet -var nsteps N [-var dump_every K]
#
# The spring network only: the disk-wall contact of eq. (2), U = V0 exp(-a l) from each disk
# surface point to the wall's surface segments, is NOT included. Run as is, the disk moves
# through the wall. The deck checks and times the springs (restitution bench, validation/lammps.rs);
# it is no impact.
#
# Units: LAMMPS lj, read as the project's units:
#   length unit = R (the mean disk radius), mass unit = m (one point; every mass is 1),
#   time unit = R/c (c the paper's 1D sound speed), energy unit = m c^2;
#   so velocities are in c, forces in m c^2/R, K2 in m c^2/R^2 and K4 in m c^2/R^4.
# timestep = the model's time_step (the disk's step), in R/c.
units           lj
dimension       2
boundary        f f p
atom_style      bond
atom_modify     sort 0 0.0
bond_style      class2
variable        nsteps index 1000
variable        dump_every index 0
read_data       network.data
group           mobile molecule {MOLECULE_DISK} {MOLECULE_WALL}
group           fixed molecule {MOLECULE_FIXED}
fix             integrate mobile nve
fix             plane all enforce2d
timestep        {dt}
thermo_style    custom step pe ke etotal
thermo_modify   norm no format float %.17g
thermo          ${{nsteps}}
if \"${{dump_every}} > 0\" then &
  \"dump traj all custom ${{dump_every}} traj.dump id mol x y vx vy\" &
  \"dump_modify traj sort id format float %.17g\"
run             ${{nsteps}}
write_dump      all custom final.dump id x y vx vy modify sort id format float %.17g
"
    )
}

/// Writes `dir/network.data` and `dir/in.verlet` for `sys` at time step `dt`.
pub fn export(
    sys: &System,
    dt: f64,
    title: &str,
    dir: &Path,
) -> Result<ExportSummary, LammpsError> {
    let write = |path: PathBuf, text: String| {
        std::fs::write(&path, text)
            .map(|_| path.clone())
            .map_err(|source| LammpsError::Write { path, source })
    };
    std::fs::create_dir_all(dir).map_err(|source| LammpsError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let data = write(dir.join("network.data"), data_file(sys, title))?;
    let input = write(dir.join("in.verlet"), input_file(dt, title))?;
    Ok(ExportSummary {
        data,
        input,
        points: sys.len(),
        fixed_points: sys.inv_mass.iter().filter(|&&w| w == 0.0).count(),
        bonds: sys.springs(),
    })
}

/// The LAMMPS binary on PATH: `lmp` (Debian's name) or `lmp_serial`.
pub fn find_lmp() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| ["lmp", "lmp_serial"].map(|name| d.join(name)))
        .find(|p| p.is_file())
}

/// What one LAMMPS run of `in.verlet` reported.
#[derive(Clone, Debug, PartialEq)]
pub struct LammpsRun {
    /// Thermo rows (step, pe, ke, etotal), unnormalised.
    pub thermo: Vec<(u64, f64, f64, f64)>,
    /// Final state sorted by id: x, y, vx, vy.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    /// LAMMPS's "Loop time" of the run (s).
    pub loop_seconds: f64,
    /// Time in the Bond section of LAMMPS's timing breakdown (s).
    pub bond_seconds: Option<f64>,
}

/// Runs `lmp -in in.verlet -var nsteps N` in `dir` (one process, log in `dir/log.lammps`) and
/// reads the thermo rows, the timing and `final.dump`.
pub fn run_lammps(lmp: &Path, dir: &Path, nsteps: u64) -> Result<LammpsRun, LammpsError> {
    let out = Command::new(lmp)
        .current_dir(dir)
        .args(["-in", "in.verlet", "-var", "nsteps", &nsteps.to_string()])
        .args(["-log", "log.lammps", "-screen", "none"])
        .output()
        .map_err(|source| LammpsError::Start {
            program: lmp.to_path_buf(),
            source,
        })?;
    let log_path = dir.join("log.lammps");
    let log = std::fs::read_to_string(&log_path).unwrap_or_default();
    if !out.status.success() {
        let tail: String = log.lines().rev().take(5).collect::<Vec<_>>().join(" | ");
        return Err(LammpsError::Failed {
            status: out.status.to_string(),
            dir: dir.to_path_buf(),
            tail,
        });
    }
    let bad = |path: &Path, reason: &str| LammpsError::Output {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    };
    let (thermo, loop_seconds, bond_seconds) = parse_log(&log).ok_or_else(|| {
        bad(
            &log_path,
            "no thermo table (Step PotEng KinEng TotEng) or no Loop time",
        )
    })?;
    let dump_path = dir.join("final.dump");
    let dump = std::fs::read_to_string(&dump_path).map_err(|e| bad(&dump_path, &e.to_string()))?;
    let rows = parse_dump(&dump).ok_or_else(|| bad(&dump_path, "not an id x y vx vy dump"))?;
    let mut run = LammpsRun {
        thermo,
        x: Vec::with_capacity(rows.len()),
        y: Vec::with_capacity(rows.len()),
        vx: Vec::with_capacity(rows.len()),
        vy: Vec::with_capacity(rows.len()),
        loop_seconds,
        bond_seconds,
    };
    for r in rows {
        run.x.push(r[0]);
        run.y.push(r[1]);
        run.vx.push(r[2]);
        run.vy.push(r[3]);
    }
    Ok(run)
}

/// One thermo row of `in.verlet`: step, pe, ke, etotal.
pub type ThermoRow = (u64, f64, f64, f64);

/// What [`parse_log`] reads: the thermo rows, the loop time (s) and the Bond time (s) if printed.
pub type ParsedLog = (Vec<ThermoRow>, f64, Option<f64>);

/// Thermo rows, loop time and Bond time from a LAMMPS log of `in.verlet`.
pub fn parse_log(log: &str) -> Option<ParsedLog> {
    let mut thermo = Vec::new();
    let mut in_table = false;
    let mut loop_seconds = None;
    let mut bond_seconds = None;
    for line in log.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.first() == Some(&"Step") && words.get(1) == Some(&"PotEng") {
            in_table = true;
            continue;
        }
        if in_table {
            let row = (|| {
                Some((
                    words.first()?.parse().ok()?,
                    words.get(1)?.parse().ok()?,
                    words.get(2)?.parse().ok()?,
                    words.get(3)?.parse().ok()?,
                ))
            })();
            match row {
                Some(r) if words.len() == 4 => {
                    thermo.push(r);
                    continue;
                }
                _ => in_table = false,
            }
        }
        if line.starts_with("Loop time of") {
            loop_seconds = words.get(3).and_then(|w| w.parse().ok());
        }
        // "Bond    | min | avg | max | %varavg | %total": the average is the third field.
        if words.first() == Some(&"Bond") && words.get(1) == Some(&"|") {
            bond_seconds = words.get(4).and_then(|w| w.parse().ok());
        }
    }
    Some((thermo, loop_seconds?, bond_seconds)).filter(|(t, _, _)| !t.is_empty())
}

/// Rows (x, y, vx, vy) of a `write_dump ... id x y vx vy modify sort id` file.
pub fn parse_dump(dump: &str) -> Option<Vec<[f64; 4]>> {
    let body = dump.split("ITEM: ATOMS id x y vx vy").nth(1)?;
    let mut rows = Vec::new();
    for (k, line) in body.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let v: Vec<&str> = line.split_whitespace().collect();
        if v.len() != 5 || v[0].parse::<usize>().ok()? != k + 1 {
            return None;
        }
        let mut r = [0.0; 4];
        for (slot, w) in r.iter_mut().zip(&v[1..]) {
            *slot = w.parse().ok()?;
        }
        rows.push(r);
    }
    Some(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_parser_reads_thermo_rows_and_timings() {
        let log = "Step PotEng KinEng TotEng \n 0 0.5 0.25 0.75 \n 10 0.25 0.5 0.75 \n\
Loop time of 0.0123 on 1 procs for 10 steps with 3 atoms\n\
Bond    | 0.0091     | 0.0092     | 0.0093     |   0.0 | 74.80\n";
        let (t, l, b) = parse_log(log).unwrap();
        assert_eq!(t, vec![(0, 0.5, 0.25, 0.75), (10, 0.25, 0.5, 0.75)]);
        assert_eq!(l, 0.0123);
        assert_eq!(b, Some(0.0092));
    }

    #[test]
    fn the_dump_parser_needs_every_id_in_order() {
        let dump = "ITEM: ATOMS id x y vx vy\n1 0.5 1 0 0\n2 1.5 2 0.125 -1\n";
        assert_eq!(
            parse_dump(dump).unwrap(),
            vec![[0.5, 1.0, 0.0, 0.0], [1.5, 2.0, 0.125, -1.0]]
        );
        assert!(parse_dump("ITEM: ATOMS id x y vx vy\n2 0 0 0 0\n").is_none());
    }
}
