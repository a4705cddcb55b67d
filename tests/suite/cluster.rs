//! The cluster recipes of `paper/cluster.md`, run as written: the Slurm job array's script parses
//! (`bash -n`) and its shards cover every pair of the `main` sweep exactly once; the GNU parallel
//! line, on the `quick` preset with 2 shards, merges into the bytes of an unsharded run.

use restitution::ensemble::spec::SweepRequest;
use std::path::{Path, PathBuf};
use std::process::Command;

const RECIPES: &str = "paper/cluster.md";

/// The first ```bash block after the heading that starts with `heading`.
fn bash_block(heading: &str) -> String {
    let text = std::fs::read_to_string(RECIPES).unwrap();
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with(heading))
        .unwrap_or_else(|| panic!("{RECIPES} has no section {heading:?}"));
    section
        .split("```bash\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .unwrap_or_else(|| panic!("{RECIPES} section {heading:?} has no bash block"))
        .to_string()
}

/// The value of `KEY=VALUE` or `--key=VALUE` in a script (the first match).
fn setting<'a>(script: &'a str, key: &str) -> &'a str {
    script
        .split_whitespace()
        .find_map(|w| w.strip_prefix(key))
        .unwrap_or_else(|| panic!("no {key} in the Slurm script"))
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("restitution-cluster-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_slurm_script_parses_and_its_shards_cover_every_pair_once() {
    let script = bash_block("Slurm job array");
    let dir = scratch("slurm");
    let file = dir.join("main.sbatch");
    std::fs::write(&file, &script).unwrap();
    let out = Command::new("bash").arg("-n").arg(&file).output().unwrap();
    assert!(
        out.status.success(),
        "bash -n {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    // The array's task ids and N, as the script gives them to `--shard "${ID}/${N}"`.
    let (first, last) = setting(&script, "--array=").split_once('-').unwrap();
    let (first, last): (usize, usize) = (first.parse().unwrap(), last.parse().unwrap());
    let n: usize = setting(&script, "N=").parse().unwrap();
    assert!(script.contains(r#"--shard "${SLURM_ARRAY_TASK_ID}/${N}""#));
    let words: Vec<&str> = script.split_whitespace().collect();
    let preset = words
        .windows(2)
        .find(|w| w[0] == "--preset")
        .map(|w| w[1])
        .expect("the Slurm script's --preset");
    let mut covered = Vec::new();
    for id in first..=last {
        let spec = SweepRequest {
            preset: Some(preset.to_string()),
            shard: Some(format!("{id}/{n}")),
            seed: Some(1),
            ..SweepRequest::default()
        }
        .spec()
        .unwrap_or_else(|e| panic!("task {id} of {first}-{last}: {e}"));
        let shard = spec.shard.unwrap();
        if covered.is_empty() {
            covered = vec![0usize; spec.pairs()];
        }
        for (p, c) in covered.iter_mut().enumerate() {
            *c += usize::from(shard.contains(p));
        }
    }
    assert_eq!(covered.len(), 21 * 100, "the main sweep's pairs");
    let wrong: Vec<usize> = (0..covered.len()).filter(|&p| covered[p] != 1).collect();
    assert!(
        wrong.is_empty(),
        "{} pairs not run exactly once (first {:?})",
        wrong.len(),
        &wrong[..wrong.len().min(5)]
    );
}

fn has_gnu_parallel() -> bool {
    Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success() && String::from_utf8_lossy(&o.stdout).contains("GNU"))
}

#[test]
fn the_gnu_parallel_line_merges_into_the_unsharded_runs_bytes() {
    if !has_gnu_parallel() {
        eprintln!("skipped: GNU parallel is not installed (Debian: apt-get install parallel)");
        return;
    }
    let block = bash_block("GNU parallel");
    let (first, rest) = block.split_once('\n').unwrap();
    assert!(
        first.starts_with("N=") && first.contains("PRESET="),
        "{first}"
    );
    let script = format!("set -euo pipefail\nN=2 PRESET=quick\n{rest}");
    let dir = scratch("parallel");
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_restitution"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(&dir)
        .env("PATH", &path)
        .env("PARALLEL", "--will-cite")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the recipe failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let whole = Command::new(&bin)
        .args([
            "sweep",
            "--preset",
            "quick",
            "--threads",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(dir.join("runs/quick-whole"))
        .output()
        .unwrap();
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let read = |d: &str| std::fs::read(dir.join(d).join("results.csv")).unwrap();
    assert!(Path::new(&dir.join("runs/quick-shard-1")).is_dir());
    assert_eq!(
        read("runs/quick"),
        read("runs/quick-whole"),
        "the merged shards' results.csv differs from the unsharded run's"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
