//! The table of observables (issue 31): every quantity one impact records, declared once, with
//! its unit, its meaning and whether the per-angle summaries average it. The one declaration
//! below makes
//!
//! - the record's fields ([`Observables`], the `observables` object of `impacts.jsonl`, in this
//!   order), and how each is taken from an impact's outcome;
//! - the observable columns of `results.csv` ([`Observables::cells`], [`OBSERVABLE_NAMES`]);
//! - the per-angle statistics ([`Summarised`], in `summary.csv` and `summary.json`);
//! - the field table of `paper/FORMATS.md` ([`formats_table`], checked by a test).
//!
//! Adding an observable is one entry here (and, in the `summarised` list, its name if the
//! summaries average it), plus the measurement in the model. Units: lengths R, times R/c, speeds
//! c, energies m c², spring constants m c²/R², spins c/R; `–` for a pure number.

use crate::model::impact::{ImpactOutcome, MaxCompression};
use crate::model::tilt::ContactEnd;
use crate::stats::Stat;
use serde::{Deserialize, Serialize};

/// Serialises f64 as a JSON number, or `null` when not finite; reads `null` back as NaN.
pub(crate) mod nullable {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// A CSV cell of a number: Rust's shortest round-trip form (the same bits always give the same
/// text), empty for a non-finite value.
pub fn num(v: f64) -> String {
    // Rust's shortest round-trip form: the same bits always give the same text.
    if v.is_finite() {
        format!("{v:?}")
    } else {
        String::new()
    }
}

/// An absent measurement is an empty cell.
pub fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// One observable as the formats document describes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObservableInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
}

/// How a field of the record becomes a CSV cell (empty where it is absent or not finite) and,
/// for the averaged ones, a number (NaN where absent, which [`Stat::of`] leaves out).
pub trait Cell {
    fn cell(&self) -> String;
    fn value(&self) -> f64;
}

impl Cell for f64 {
    fn cell(&self) -> String {
        num(*self)
    }
    fn value(&self) -> f64 {
        *self
    }
}

impl Cell for Option<f64> {
    fn cell(&self) -> String {
        opt(*self)
    }
    fn value(&self) -> f64 {
        self.unwrap_or(f64::NAN)
    }
}

impl Cell for u64 {
    fn cell(&self) -> String {
        self.to_string()
    }
    fn value(&self) -> f64 {
        *self as f64
    }
}

impl Cell for usize {
    fn cell(&self) -> String {
        self.to_string()
    }
    fn value(&self) -> f64 {
        *self as f64
    }
}

impl Cell for Option<usize> {
    fn cell(&self) -> String {
        self.map_or(String::new(), |n| n.to_string())
    }
    fn value(&self) -> f64 {
        self.map_or(f64::NAN, |n| n as f64)
    }
}

impl Cell for Option<ContactEnd> {
    fn cell(&self) -> String {
        self.map_or(String::new(), |a| a.as_str().to_string())
    }
    fn value(&self) -> f64 {
        f64::NAN
    }
}

/// A finite value, or none.
fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|v| v.is_finite())
}

macro_rules! observables {
    (
        records {
            $(
                $(#[$attr:meta])*
                $name:ident: $ty:ty, $unit:literal, $meaning:literal,
                |$o:ident, $mc:ident| $from:expr;
            )*
        }
        summarised { $($s:ident),* $(,)? }
    ) => {
        /// Every observable of one successful impact, flat: the `observables` object of a line of
        /// `impacts.jsonl`. Non-finite values are stored as `null` and read back as NaN; a field
        /// added after a run was made is absent (`None`) in its older records. (`Default` is all
        /// zeros, for hand-made records.)
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        pub struct Observables {
            $(
                #[doc = $meaning]
                $(#[$attr])*
                pub $name: $ty,
            )*
        }

        /// The observables' names, in the record's (and `results.csv`'s) order.
        pub const OBSERVABLE_NAMES: &[&str] = &[$(stringify!($name)),*];

        /// Every observable with its unit and meaning, in the record's order.
        pub const OBSERVABLE_TABLE: &[ObservableInfo] = &[$(ObservableInfo {
            name: stringify!($name),
            unit: $unit,
            meaning: $meaning,
        }),*];

        impl Observables {
            /// The record's fields as the cells of a `results.csv` row, in [`OBSERVABLE_NAMES`]'s
            /// order.
            pub fn cells(&self) -> Vec<String> {
                vec![$(Cell::cell(&self.$name)),*]
            }

            /// The observables measured by one impact, before the derived ones
            /// ([`Observables::with_derived`]).
            fn measured(o: &ImpactOutcome, mc: Option<&MaxCompression>) -> Observables {
                Observables {
                    $($name: {
                        let ($o, $mc) = (o, mc);
                        $from
                    },)*
                }
            }
        }

        /// The per-angle statistics of the averaged observables ([`SUMMARISED_NAMES`]).
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Summarised {
            $(pub $s: Stat,)*
        }

        /// The averaged observables' names, in the summaries' column order.
        pub const SUMMARISED_NAMES: &[&str] = &[$(stringify!($s)),*];

        impl Summarised {
            /// Mean, sd and SE of each averaged observable over `records` (an absent value is
            /// left out).
            pub fn of<'a>(records: impl Iterator<Item = &'a Observables> + Clone) -> Summarised {
                Summarised {
                    $($s: Stat::of(records.clone().map(|r| Cell::value(&r.$s))),)*
                }
            }

            /// Each averaged observable's name and statistics, in [`SUMMARISED_NAMES`]'s order.
            pub fn named(&self) -> Vec<(&'static str, &Stat)> {
                vec![$((stringify!($s), &self.$s)),*]
            }
        }
    };
}

observables! {
    records {
        #[serde(with = "nullable")]
        e: f64, "–", "normal restitution, e = −v(τc)·n / v(0)·n (eq. 1)",
            |o, _mc| o.e;
        #[serde(with = "nullable")]
        mu: f64, "–", "|J·t| / |J·n|, J the impulse of the contact",
            |o, _mc| o.mu;
        #[serde(with = "nullable")]
        omega: f64, "c/R", "the spin after the impact, counter-clockwise positive",
            |o, _mc| o.omega;
        #[serde(with = "nullable")]
        tau_c: f64, "R/c", "the contact time τc",
            |o, _mc| o.tau_c;
        #[serde(with = "nullable")]
        slide_length: f64, "R", "travel along t during contact",
            |o, _mc| o.slide_length;
        #[serde(with = "nullable")]
        energy_error: f64, "–", "the largest relative error of the total energy during the run",
            |o, _mc| o.energy_error;
        steps: u64, "–", "outer steps of the integrator",
            |o, _mc| o.steps;
        force_evaluations: u64, "–", "force evaluations (the disk's inner ones included)",
            |o, _mc| o.force_evaluations;
        springs: usize, "–", "springs of the network",
            |o, _mc| o.springs;
        points: usize, "–", "points of the network",
            |o, _mc| o.points;
        #[serde(with = "nullable")]
        vt_initial: f64, "c", "the centre-of-mass velocity along t before the impact",
            |o, _mc| o.v_initial[0];
        #[serde(with = "nullable")]
        vn_initial: f64, "c", "the centre-of-mass velocity along n before the impact",
            |o, _mc| o.v_initial[1];
        #[serde(with = "nullable")]
        vt_final: f64, "c", "the centre-of-mass velocity along t after the impact",
            |o, _mc| o.v_final[0];
        #[serde(with = "nullable")]
        vn_final: f64, "c", "the centre-of-mass velocity along n after the impact",
            |o, _mc| o.v_final[1];
        #[serde(with = "nullable")]
        energy_initial: f64, "m c²", "the total energy at the start",
            |o, _mc| o.budget.initial;
        #[serde(with = "nullable")]
        energy_translation: f64, "m c²", "the disk's translational energy at the end",
            |o, _mc| o.budget.disk_translation;
        #[serde(with = "nullable")]
        energy_rotation: f64, "m c²", "the disk's rotational energy at the end",
            |o, _mc| o.budget.disk_rotation;
        #[serde(with = "nullable")]
        energy_vibration: f64, "m c²", "the disk's internal vibration energy at the end",
            |o, _mc| o.budget.disk_vibration;
        #[serde(with = "nullable")]
        energy_wall: f64, "m c²", "the wall's energy at the end",
            |o, _mc| o.budget.wall;
        #[serde(with = "nullable")]
        energy_contact: f64, "m c²", "the contact potential at the end",
            |o, _mc| o.budget.contact;
        #[serde(with = "nullable")]
        end_margin: f64, "R", "the closest approach of the disk's centre to a fixed end of the wall",
            |o, _mc| o.end_margin;
        #[serde(with = "nullable")]
        compression_time: f64, "R/c",
            "the time of maximum compression (the centre's normal velocity turns positive); none if never reached",
            |_o, mc| mc.map_or(f64::NAN, |m| m.time);
        #[serde(with = "nullable")]
        x_a: f64, "R", "at maximum compression: the contact's end A",
            |_o, mc| mc.map_or(f64::NAN, |m| m.x_a);
        #[serde(with = "nullable")]
        x_b: f64, "R", "at maximum compression: the contact's end B",
            |_o, mc| mc.map_or(f64::NAN, |m| m.x_b);
        #[serde(with = "nullable")]
        x_c: f64, "R", "at maximum compression: the disk's lowest point",
            |_o, mc| mc.map_or(f64::NAN, |m| m.x_c);
        contact_points: usize, "–", "disk surface points in contact at maximum compression",
            |_o, mc| mc.map_or(0, |m| m.points);
        #[serde(with = "nullable")]
        disk_mean_rest: f64, "R", "the mean rest length of the disk's springs",
            |o, _mc| o.disk_mean_rest;
        #[serde(with = "nullable")]
        wall_mean_rest: f64, "R", "the mean rest length of the wall's springs",
            |o, _mc| o.wall_mean_rest;
        #[serde(with = "nullable")]
        disk_ka: f64, "m c²/R²", "the disk's linear spring constant k_a",
            |o, _mc| o.disk_ka;
        #[serde(with = "nullable")]
        wall_ka: f64, "m c²/R²", "the wall's linear spring constant k_a",
            |o, _mc| o.wall_ka;
        #[serde(default)]
        xc_minus_xa: Option<f64>, "R", "signed x_c − x_a at maximum compression (C13)",
            |_o, mc| finite(mc.map(|m| m.xc_minus_xa));
        #[serde(default)]
        a_end: Option<ContactEnd>, "–",
            "whether the end A at x_a is `trailing` or `leading` along the motion; none at normal incidence",
            |_o, mc| mc.and_then(|m| m.a_end);
        #[serde(default)]
        tan_alpha_chord: Option<f64>, "–",
            "slope of the wall's surface over [x_a, x_b] at maximum compression: the chord",
            |_o, mc| finite(mc.and_then(|m| m.tan_alpha_chord));
        #[serde(default)]
        tan_alpha_fit: Option<f64>, "–",
            "slope of the wall's surface over [x_a, x_b] at maximum compression: least squares",
            |_o, mc| finite(mc.and_then(|m| m.tan_alpha_fit));
        #[serde(default)]
        fit_points: Option<usize>, "–", "wall surface points behind `tan_alpha_fit`",
            |_o, mc| mc.map(|m| m.fit_points);
        #[serde(default)]
        tan_alpha_deform_chord: Option<f64>, "–",
            "slope of the wall surface's displacement y − y₀ over [x_a, x_b] at maximum compression, eq. (5)'s rotation: the chord",
            |_o, mc| finite(mc.and_then(|m| m.tan_alpha_deform_chord));
        #[serde(default)]
        tan_alpha_deform_fit: Option<f64>, "–",
            "slope of the wall surface's displacement y − y₀ over [x_a, x_b] at maximum compression, eq. (5)'s rotation: least squares (C17)",
            |_o, mc| finite(mc.and_then(|m| m.tan_alpha_deform_fit));
        #[serde(default)]
        slip: Option<f64>, "c",
            "v_t + ωR of the disk at release: > 0 while its bottom still slides forward (derived on reading from `vt_final` and `omega` where absent)",
            |_o, _mc| None;
        #[serde(default)]
        slip_ratio: Option<f64>, "–",
            "slip / v_t(0): 1 for free sliding, < 0.25 gripped, < −0.25 reversed; none at Ψ1 = 0",
            |_o, _mc| None;
    }
    summarised {
        e, mu, omega, tau_c, slide_length, energy_error, tan_alpha_chord, tan_alpha_fit,
        xc_minus_xa, tan_alpha_deform_chord, tan_alpha_deform_fit, slip, slip_ratio,
    }
}

/// A contact whose slip ratio at release is below this gripped (issue 22: the contact stopped
/// sliding forward, reversal included); below its negative it reversed.
pub const GRIP_RATIO: f64 = 0.25;

impl Observables {
    /// The slip v_t + ωR at release and its ratio to v_t(0), from `vt_final`, `omega` and
    /// `vt_initial` (R = 1 in the units of the model).
    pub fn slip_of(vt_final: f64, omega: f64, vt_initial: f64) -> (Option<f64>, Option<f64>) {
        let slip = vt_final + omega;
        let ratio = slip / vt_initial;
        (
            slip.is_finite().then_some(slip),
            (vt_initial != 0.0 && ratio.is_finite()).then_some(ratio),
        )
    }

    /// The observables with the derived columns (`slip`, `slip_ratio`) filled in where a record
    /// written before they were stored lacks them.
    pub fn with_derived(mut self) -> Observables {
        if self.slip.is_none() {
            (self.slip, self.slip_ratio) =
                Self::slip_of(self.vt_final, self.omega, self.vt_initial);
        }
        self
    }
}

impl From<&ImpactOutcome> for Observables {
    fn from(o: &ImpactOutcome) -> Self {
        Observables::measured(o, o.max_compression.as_ref()).with_derived()
    }
}

/// The Markdown table of the observables for `paper/FORMATS.md`: field, unit, meaning, and
/// whether `summary.csv` averages it.
pub fn formats_table() -> String {
    let mut s =
        String::from("| field | unit | meaning | averaged per angle |\n|---|---|---|---|\n");
    for o in OBSERVABLE_TABLE {
        let averaged = if SUMMARISED_NAMES.contains(&o.name) {
            "yes"
        } else {
            ""
        };
        let meaning = o.meaning.replace('|', "\\|");
        s.push_str(&format!(
            "| `{}` | {} | {meaning} | {averaged} |\n",
            o.name, o.unit
        ));
    }
    s
}
