//! ν and E of the random lattice under each stretching protocol at several aspect ratios
//! (issue 22, item 5): does any protocol and specimen shape give the paper's ν = 0.075 (C1), and
//! what E then? The same lattices as the full validation (its first seed and count, its area and
//! density), linear solves only; E in m c²/R² under the default reading, through the full
//! validation's k_a conversion, and per unit k_a^(d). Written as `paper/elastic-protocols.csv` by
//! `restitution elastic-protocols`.

use crate::model::params::{ModelParams, UnitsReading};
use crate::validation::elastic::{survey, ElasticError, Protocol};
use crate::validation::validate::{Plan, ValidationReport};
use serde::{Deserialize, Serialize};

/// The aspect ratios (width/height at the survey's area) of the table.
pub const ASPECTS: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// One protocol at one aspect ratio.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProtocolRow {
    pub protocol: Protocol,
    pub aspect: f64,
    pub nu_mean: f64,
    pub nu_sd: f64,
    /// E of the disk in m c²/R² under `reading`.
    pub e_mean: f64,
    pub e_sd: f64,
    pub n: usize,
    pub reading: UnitsReading,
    /// E per unit k_a^(d) (the lattice's own modulus).
    pub e_per_ka_mean: f64,
}

/// The table on the full validation's lattices; `validation` (a full run's report) supplies
/// the k_a of `reading`.
pub fn protocol_table(
    params: &ModelParams,
    validation: &ValidationReport,
    reading: UnitsReading,
) -> Result<Vec<ProtocolRow>, ElasticError> {
    let mut spec = Plan::full().moduli;
    spec.aspects = ASPECTS.to_vec();
    spec.strains.clear();
    let ka = validation
        .moduli
        .conversions
        .iter()
        .find(|c| c.reading == reading)
        .map_or(f64::NAN, |c| c.disk_ka);
    Ok(survey(params, &spec)?
        .into_iter()
        .map(|c| ProtocolRow {
            protocol: c.protocol,
            aspect: c.aspect,
            nu_mean: c.poisson.mean,
            nu_sd: c.poisson.sd,
            e_mean: c.youngs.mean * ka,
            e_sd: c.youngs.sd * ka,
            n: c.poisson.n,
            reading,
            e_per_ka_mean: c.youngs.mean,
        })
        .collect())
}

/// The table as CSV.
pub fn csv(rows: &[ProtocolRow]) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("in-memory CSV");
    }
    w.into_inner().expect("in-memory CSV")
}

/// A protocol table that cannot be read back.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct ProtocolsError {
    pub path: String,
    #[source]
    pub source: csv::Error,
}

/// The table read back from its CSV.
pub fn read_csv(path: &std::path::Path) -> Result<Vec<ProtocolRow>, ProtocolsError> {
    let err = |source| ProtocolsError {
        path: path.display().to_string(),
        source,
    };
    let mut r = csv::Reader::from_path(path).map_err(err)?;
    r.deserialize()
        .collect::<Result<Vec<ProtocolRow>, _>>()
        .map_err(err)
}

/// The aspect ratio at which the linear interpolation of ν between neighbouring aspects of one
/// protocol meets `nu`, with E interpolated there: (protocol, aspect, E).
pub fn where_nu_is(rows: &[ProtocolRow], nu: f64) -> Vec<(Protocol, f64, f64)> {
    let mut out = Vec::new();
    for protocol in [Protocol::FreeEdges, Protocol::ClampedGrips] {
        let mut r: Vec<&ProtocolRow> = rows.iter().filter(|r| r.protocol == protocol).collect();
        r.sort_by(|a, b| a.aspect.total_cmp(&b.aspect));
        for w in r.windows(2) {
            let (a, b) = (w[0], w[1]);
            if (a.nu_mean - nu) * (b.nu_mean - nu) <= 0.0 && a.nu_mean != b.nu_mean {
                let f = (nu - a.nu_mean) / (b.nu_mean - a.nu_mean);
                out.push((
                    protocol,
                    a.aspect + f * (b.aspect - a.aspect),
                    a.e_mean + f * (b.e_mean - a.e_mean),
                ));
            }
        }
    }
    out
}

/// The section of VALIDATION.md: the table and where, if anywhere, ν meets `nu_paper`.
pub fn markdown(rows: &[ProtocolRow], nu_paper: f64, e_paper: f64) -> String {
    let mut s = String::from(
        "## ν and E under each protocol and aspect ratio\n\nThe full validation's 24 lattices \
         stretched at five aspect ratios (width/height at the same area), linear solves \
         (`restitution elastic-protocols`, `paper/elastic-protocols.csv`); E in m c²/R² under the \
         default reading.\n\n| protocol | aspect | ν (mean ± sd) | E (mean ± sd) | n |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {:.4} ± {:.4} | {:.0} ± {:.0} | {} |\n",
            r.protocol, r.aspect, r.nu_mean, r.nu_sd, r.e_mean, r.e_sd, r.n
        ));
    }
    let hits = where_nu_is(rows, nu_paper);
    s.push('\n');
    if hits.is_empty() {
        s.push_str(&format!(
            "No protocol gives the paper's ν = {nu_paper} at any aspect ratio tried.\n\n"
        ));
    } else {
        for (p, aspect, e) in hits {
            s.push_str(&format!(
                "The paper's ν = {nu_paper} is met under {p} at an aspect ratio of about {aspect:.2} \
                 (interpolated), where E ≈ {e:.0} m c²/R², {:.1} times the paper's {e_paper}. ",
                e / e_paper
            ));
        }
        s.push_str(
            "Clamped grips keep the gripped edges from contracting; in a specimen short along the \
             pull (aspect 0.25: a quarter as long as it is high) they reach most of it, so its \
             apparent ν falls towards 0. Free edges (uniaxial \
             stress, the lattice's own ν) give 0.28–0.30 at every aspect ratio.\n\n",
        );
    }
    s
}
