//! `launchopt montecarlo --versus KEY=VALUE`: any two variants of a problem flown on the same
//! draws (common random numbers), with paired ratios. A rigid variant reproduces the rigid
//! reference bit for bit, a variant reproduces its own problem's run bit for bit, the output
//! names the sides, threads and shards agree, and a variant that cannot be paired is refused.

use std::path::Path;

use assert_cmd::Command;
use serde_json::Value;

const MC: &str = "problems/cochran1980_montecarlo.toml";
const AEROBEE: &str = "problems/aerobee150a_85deg_montecarlo.toml";
const AEROBEE_TVC: &str = "problems/aerobee150a_85deg_montecarlo_tvc.toml";

fn launchopt() -> Command {
    Command::cargo_bin("launchopt").unwrap()
}

/// Run `montecarlo problem --n n … --out dir` and read its JSON and CSV.
fn run(problem: &str, n: &str, args: &[&str], dir: &Path) -> (Value, Vec<Vec<String>>, String) {
    let o = launchopt()
        .args(["montecarlo", problem, "--n", n, "--bootstrap", "200"])
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let json: Value =
        serde_json::from_slice(&std::fs::read(dir.join("montecarlo.json")).unwrap()).unwrap();
    let mut csv = csv::Reader::from_path(dir.join("samples.csv")).unwrap();
    let mut rows = vec![csv
        .headers()
        .unwrap()
        .iter()
        .map(String::from)
        .collect::<Vec<_>>()];
    rows.extend(
        csv.records()
            .map(|r| r.unwrap().iter().map(String::from).collect::<Vec<_>>()),
    );
    (json, rows, stdout)
}

/// The values of CSV column `name`.
fn column(rows: &[Vec<String>], name: &str) -> Vec<String> {
    let k = rows[0]
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", rows[0]));
    rows[1..].iter().map(|r| r[k].clone()).collect()
}

/// The rigid reference is the problem with every launcher joint locked: a variant that locks
/// them by its own key (`launcher.free_axes = []`) flies the same rockets to the same bits, so
/// its statistics, intervals and ratios are the default run's.
#[test]
fn a_rigid_variant_is_the_rigid_reference_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let (plain, pc, _) = run(MC, "40", &[], &tmp.path().join("plain"));
    let (vs, vc, out) = run(
        MC,
        "40",
        &["--versus", "launcher.free_axes=[]"],
        &tmp.path().join("vs"),
    );
    for side in ["range", "deflection"] {
        assert_eq!(
            column(&pc, &format!("rigid_{side}_m")),
            column(&vc, &format!("variant_{side}_m"))
        );
        assert_eq!(
            column(&pc, &format!("compliant_{side}_m")),
            column(&vc, &format!("base_{side}_m"))
        );
    }
    // Metres to the bit; the angles differ by convention only: the rigid reference's are at
    // the compliant nominal range, a variant's at its own (here the rigid nominal range).
    for key in ["stats", "intervals"] {
        assert_eq!(plain["rigid"][key], vs["variant"][key], "{key}");
    }
    assert_eq!(plain["compliant"], vs["base"]);
    assert_eq!(plain["ratio"], vs["ratio"]);
    // The output names the sides: no key of a --versus run calls the variant "rigid".
    let text = vs.to_string();
    assert!(!text.contains("\"rigid") && !text.contains("\"compliant"));
    assert_eq!(
        vs["versus"]["overrides"],
        serde_json::json!(["launcher.free_axes=[]"])
    );
    assert!(out.contains("base / variant: CEP"), "{out}");
    assert!(out.contains("variant (launcher.free_axes=[])"), "{out}");
    let md = std::fs::read_to_string(tmp.path().join("vs/montecarlo.md")).unwrap();
    assert!(md.contains("## Base / variant"), "{md}");
}

/// Switching the Aerobee's controller off by `--versus rocket.tvc.enabled=false` flies, sample
/// for sample, what the problem without the controller flies; with the regulator the pattern
/// is tighter in both planes, and the paired interval is narrower than the unpaired one.
#[test]
fn switching_the_controller_off_is_the_uncontrolled_problem_sample_for_sample() {
    let tmp = tempfile::tempdir().unwrap();
    let (free, fc, _) = run(AEROBEE, "16", &[], &tmp.path().join("free"));
    let (vs, vc, _) = run(
        AEROBEE_TVC,
        "16",
        &["--versus", "rocket.tvc.enabled=false"],
        &tmp.path().join("vs"),
    );
    for side in ["range", "deflection"] {
        assert_eq!(
            column(&fc, &format!("compliant_{side}_m")),
            column(&vc, &format!("variant_{side}_m"))
        );
    }
    assert_eq!(free["compliant"]["stats"], vs["variant"]["stats"]);
    let ratio = |k: &str| vs["ratio"][k]["value"].as_f64().unwrap();
    assert!(ratio("sigma_range") < 0.5, "{}", vs["ratio"]);
    assert!(ratio("sigma_deflection") < 0.5, "{}", vs["ratio"]);
    let width = |k: &str| {
        vs["ratio"][k]["high"].as_f64().unwrap() - vs["ratio"][k]["low"].as_f64().unwrap()
    };
    assert!(width("cep") < width("cep_unpaired"), "{}", vs["ratio"]);
}

/// A variant laid another way (another azimuth, another elevation) is measured about its own
/// line of fire and its angles at its own nominal range: its side of the run is, bit for bit,
/// what a run of the problem set that way gives (before, the variant's points were projected
/// on the base's azimuth — σ range and σ deflection swapped at 90° — and its angles divided by
/// the base's range).
#[test]
fn a_variant_laid_another_way_is_measured_as_its_own_run() {
    let tmp = tempfile::tempdir().unwrap();
    for (k, set) in ["launch.azimuth_deg=90", "launch.elevation_deg=30"]
        .iter()
        .enumerate()
    {
        let (own, oc, _) = run(
            MC,
            "12",
            &["--set", set],
            &tmp.path().join(format!("own{k}")),
        );
        let (vs, vc, _) = run(
            MC,
            "12",
            &["--versus", set],
            &tmp.path().join(format!("vs{k}")),
        );
        for side in ["range", "deflection"] {
            assert_eq!(
                column(&oc, &format!("compliant_{side}_m")),
                column(&vc, &format!("variant_{side}_m")),
                "{set}"
            );
        }
        let (o, v) = (&own["compliant"], &vs["variant"]);
        for key in ["stats", "cep", "sigma_range", "sigma_deflection", "cep_aim"] {
            assert_eq!(o[key], v[key], "{set}: {key}");
        }
    }
}

/// A `--versus` run is as deterministic as any: 1 and 2 threads, one process and merged shards
/// write the same bytes; a shard of another variant is refused by the merge.
#[test]
fn versus_threads_and_shards_give_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let go = |args: &[&str]| {
        launchopt()
            .args(["montecarlo", MC, "--n", "12", "--bootstrap", "100"])
            .args(["--versus", "launcher.frequency_hz=8"])
            .args(args)
            .assert()
            .success();
    };
    let (one, shards) = crate::common::threads_and_shards_agree(t, 3, &go);
    assert!(
        one.len() == 7,
        "{:?}",
        one.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    let other = t.join("other.json");
    launchopt()
        .args(["montecarlo", MC, "--n", "12", "--bootstrap", "100"])
        .args([
            "--versus",
            "launcher.frequency_hz=9",
            "--shard",
            "1/3",
            "--out",
        ])
        .arg(&other)
        .assert()
        .success();
    let o = launchopt()
        .args(["merge", t.join("bad").to_str().unwrap()])
        .args([&shards[0], other.to_str().unwrap(), &shards[2]])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--versus variant"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!t.join("bad").exists());
}

/// What cannot be compared is refused before any flight, naming the key.
#[test]
fn a_variant_that_cannot_be_paired_is_refused() {
    let refused = |versus: &[&str], expect: &str| {
        let mut c = launchopt();
        c.args(["montecarlo", MC, "--n", "4"]);
        for v in versus {
            c.args(["--versus", v]);
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{versus:?}: {err}");
        assert!(err.contains(expect), "{versus:?}: {err}");
    };
    // The problem's own value: nothing to compare.
    refused(
        &["launcher.frequency_hz=5"],
        "the variant is the problem itself",
    );
    // Another lot: the draws would differ.
    refused(
        &["dispersion.impulse_scale.sigma=0.02"],
        "both sides fly one drawn lot",
    );
    // A bad value names the key and says it is the variant's.
    refused(
        &["launcher.frequency_hz=-3"],
        "the variant (--versus launcher.frequency_hz=-3)",
    );
    refused(
        &["launcher.frequency_hz=-3"],
        "(given as --versus launcher.frequency_hz=-3)",
    );
    refused(&["end.condition=\"tube_exit\""], "tube_exit");
}

/// The default comparison of an already rigid launcher with its rigid twin would fly every
/// rocket twice for ratios of 1: it is flown once and the run says so.
#[test]
fn an_already_rigid_launcher_is_flown_once_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let (json, rows, out) = run(
        MC,
        "12",
        &["--set", "launcher.free_axes=[]"],
        &tmp.path().join("rigid"),
    );
    assert!(out.contains("already rigid"), "{out}");
    assert!(out.contains("flown once"), "{out}");
    assert_eq!(json["rigid_is_compliant"], Value::Bool(true));
    assert_eq!(
        column(&rows, "compliant_range_m"),
        column(&rows, "rigid_range_m")
    );
    assert_eq!(json["ratio"]["cep"]["value"].as_f64(), Some(1.0));
    let md = std::fs::read_to_string(tmp.path().join("rigid/montecarlo.md")).unwrap();
    assert!(md.contains("already rigid"), "{md}");
}
