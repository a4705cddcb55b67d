//! The units-reading audit (MODEL.md §6) and the validation report: the sound speed of the
//! lattice against the continuum value, the τc formula, a tiny audit whose table and choice are
//! computed, and a smoke run of the whole report.

use restitution::claims::evidence::ClaimInputs;
use restitution::claims::judge::judge;
use restitution::claims::ledger::Verdict;
use restitution::model::params::{ContactForm, ModelParams, UnitsReading};
use restitution::report::tables::validation_verdicts_md;
use restitution::validation::audit::{
    pulse_sound_speed, run_audit, sound_speed, tau_c_formula, AuditSpec, Variant,
};
use restitution::validation::elastic::Specimen;
use restitution::validation::markdown::write_report;
use restitution::validation::validate::{json_summary, run_validation, Plan};

/// The pulse front is timed at half height between two stations; lattice dispersion and the
/// finite band shift it by a few percent.
const PULSE_TOLERANCE: f64 = 0.04;

#[test]
fn tau_c_formula_gives_six_point_zero_three_at_a_tenth_of_c() {
    // π √ln(40) = 6.0336...
    assert!((tau_c_formula(0.1) - 6.0336).abs() < 1e-3);
}

#[test]
fn plane_pulse_in_a_perfect_triangular_lattice_travels_at_the_continuum_speed() {
    // c_L² = (λ + 2μ)/ρ with λ = μ = √3 k/4 and ρ = 2m/(√3 a²): c_L = a √(9k/(8m)).
    let s = Specimen::triangular(120, 12, 1.0);
    let c = pulse_sound_speed(&s);
    let want = (9.0f64 / 8.0).sqrt();
    assert!((c / want - 1.0).abs() < PULSE_TOLERANCE, "{c} vs {want}");
}

#[test]
fn pulse_and_moduli_agree_on_the_random_lattice() {
    let p = ModelParams::default();
    let s = sound_speed(
        &p,
        4.0,
        1.0,
        400.0 / std::f64::consts::PI,
        1,
        &[UnitsReading::LatticeSound],
    )
    .expect("strip");
    assert!(
        (s.pulse / s.from_moduli - 1.0).abs() < 0.1,
        "pulse {} moduli {}",
        s.pulse,
        s.from_moduli
    );
    // Under the lattice-sound reading c is l̄ √(k/m) of the disk: c_L is of order c.
    let [disk, wall] = s.per_reading["lattice-sound"];
    assert!(disk > 0.7 && disk < 1.5, "disk c_L = {disk} c");
    assert!((wall / disk - 0.1).abs() < 0.03, "the wall is 100x softer");
}

#[test]
fn tiny_audit_computes_its_table_and_prefers_a_reading_whose_impacts_complete() {
    let base = |reading| Variant {
        reading,
        roughness: 0.03,
        contact_form: ModelParams::default().contact_form,
    };
    let spec = AuditSpec {
        disk_points: 200,
        wall_points: 1000,
        disks: 1,
        first_seed: 1,
        psi: vec![0.0],
        variants: vec![base(UnitsReading::Literal), base(UnitsReading::WallSound)],
        max_time: 40.0,
        // The literal reading gets the same time as the others: about seven times the contact
        // time of the formula, so its failure to release is the reading's, not the cap's.
        literal_max_time: 40.0,
    };
    let a = run_audit(&spec, restitution::validation::quiet).expect("audit");
    assert_eq!(a.rows.len(), 2);
    assert_eq!(a.lines.len(), 2);
    let literal = &a.lines[0];
    assert_eq!(
        literal.released, 0,
        "the literal impact does not end within 40 R/c"
    );
    let wall = &a.lines[1];
    assert_eq!(wall.released, 1);
    let tau = wall.tau_c_normal.expect("released").mean;
    assert!(tau > 0.3 * wall.tau_c_formula && tau < 5.0 * wall.tau_c_formula);
    assert_eq!(a.choice.reading, "wall-sound");
}

#[test]
fn smoke_report_has_the_summary_keys_and_is_written_atomically() {
    let mut plan = Plan::default_run();
    plan.moduli.area = 1.0;
    plan.moduli.lattices = 2;
    plan.moduli.relaxed_lattices = 1;
    plan.moduli.strains = vec![1e-3];
    plan.order_sizes = (60, 300);
    plan.order_halvings = 2;
    plan.order_periods = 5.0;
    plan.drift_disk_points = 40;
    plan.drift_steps = 2000;
    plan.impact_sizes = (100, 500);
    plan.impact_readings = vec![UnitsReading::WallSound];
    plan.impact_forms = vec![ContactForm::SegmentSum];
    plan.impact_psi = vec![0.0];
    plan.impact_max_time = 30.0;
    plan.contact_sizes = (100, 500);
    plan.contact_time_steps = vec![2e-3, 1e-3];
    plan.audit = AuditSpec {
        psi: vec![0.0],
        variants: vec![Variant {
            reading: UnitsReading::WallSound,
            roughness: 0.03,
            contact_form: ContactForm::Gradient,
        }],
        ..AuditSpec::standard(100, 500, 1)
    };
    let r = run_validation(&plan, restitution::validation::quiet).expect("runs");
    let j = json_summary(&r);
    for key in [
        "youngs_modulus",
        "poisson_ratio",
        "order_fourth",
        "order_verlet",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    assert!(j["youngs_modulus"]["n"].as_u64() == Some(2));
    // The verdicts are the claims judge's, on this report; C14 waits for the main sweep.
    let inputs = ClaimInputs {
        validation: Some(Box::new(r.clone())),
        ..ClaimInputs::default()
    };
    let judged = judge(&inputs).expect("the ledger's numbers are valid");
    let c14 = judged.iter().find(|v| v.id == "C14").expect("C14");
    assert_eq!(c14.verdict, Verdict::Inconclusive, "{}", c14.reason);
    // The report reads back from its JSON as the typed struct.
    let back: restitution::validation::validate::ValidationReport =
        serde_json::from_value(serde_json::to_value(&r).expect("serialisable")).expect("typed");
    assert_eq!(back.moduli.cases.len(), r.moduli.cases.len());
    let dir = tempfile::tempdir().expect("tempdir");
    write_report(&r, dir.path(), &validation_verdicts_md(&judged)).expect("written");
    let md = std::fs::read_to_string(dir.path().join("VALIDATION.md")).expect("md");
    assert!(md.contains("## Verdicts"));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
}

/// The reading is not chosen on noise: means a standard error or two either side of a clue's
/// threshold count as meeting it, so the tie goes to the τc nearest the formula.
#[test]
fn clues_on_means_allow_for_their_standard_errors() {
    use restitution::stats::Stat;
    use restitution::validation::audit::{choose_reading, AuditLine};
    let spec = AuditSpec::standard(400, 2000, 3);
    let stat = |mean: f64| {
        Some(Stat {
            mean,
            sd: 0.15,
            n: 3,
        })
    };
    let line = |reading: UnitsReading, tau: f64, mu3: f64| AuditLine {
        variant: Variant {
            reading,
            roughness: 0.03,
            contact_form: ModelParams::default().contact_form,
        }
        .label(),
        reading: reading.to_string(),
        roughness: 0.03,
        contact_form: ModelParams::default().contact_form,
        sound_disk: 1.0,
        sound_wall: 1.0,
        tau_c_normal: stat(tau),
        tau_c_formula: 6.03,
        slide_at_6: stat(1.0),
        room: 3.0,
        e: spec.psi.iter().map(|_| stat(0.85)).collect(),
        mu: spec.psi.iter().map(|_| stat(mu3)).collect(),
        statuses: Default::default(),
        released: 9,
        impacts: 9,
    };
    let lines = [
        line(UnitsReading::Scale(30.0), 20.2, 0.191),
        line(UnitsReading::WallSound, 11.2, 0.212),
    ];
    let choice = choose_reading(&spec, &lines);
    assert_eq!(choice.reading, "wall-sound", "{}", choice.reasoning);
}
