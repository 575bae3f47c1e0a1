//! Property-based fuzzing of the problem reader and the simulator (proptest): each case takes
//! a bundled problem and mutates one key — deletes it, sets it to an out-of-range or
//! non-finite number, to a value of the wrong type, or reshapes an array — then reads and, if
//! valid, flies it. Properties: no panic; an error names a dotted field of the problem (or the
//! file); a valid problem flies to a finite end state or fails with a typed error. The case
//! count is bounded (`PROPTEST_CASES`, default 96 here) so CI stays within its budget.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use launchopt::problem::ProblemDoc;
use launchopt::sim::Simulator;
use proptest::prelude::*;

const PROBLEMS: [&str; 4] = [
    "problems/cochran1980_nontipoff.toml",
    "problems/cochran1980_tipoff.toml",
    "problems/mrl1977_6in_one_round.toml",
    "problems/cochran1980_montecarlo.toml",
];

/// Every dotted leaf key of a TOML table, with its value.
fn leaves(t: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in t {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(sub) => leaves(sub, &key, out),
            _ => out.push((key, v.clone())),
        }
    }
}

/// One mutation of a key's value.
#[derive(Clone, Debug)]
enum Mutation {
    Delete,
    Number(f64),
    Text(String),
    Bool(bool),
    Truncate(usize),
    Empty,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        Just(Mutation::Delete),
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(1e308),
            Just(-1e308),
            Just(1e-308),
            Just(0.0),
            Just(-1.0),
            -1e6f64..1e6,
        ]
        .prop_map(Mutation::Number),
        "[a-z_]{0,8}".prop_map(Mutation::Text),
        any::<bool>().prop_map(Mutation::Bool),
        (0usize..4).prop_map(Mutation::Truncate),
        Just(Mutation::Empty),
    ]
}

fn apply(doc: &ProblemDoc, key: &str, old: &toml::Value, m: &Mutation) -> Option<ProblemDoc> {
    let mut d = doc.clone();
    let value = match m {
        Mutation::Delete => {
            d.remove(key);
            return Some(d);
        }
        Mutation::Number(x) => toml::Value::Float(*x),
        Mutation::Text(s) => toml::Value::String(s.clone()),
        Mutation::Bool(b) => toml::Value::Boolean(*b),
        Mutation::Truncate(n) => match old {
            toml::Value::Array(a) => toml::Value::Array(a.iter().take(*n).cloned().collect()),
            _ => return None,
        },
        Mutation::Empty => toml::Value::Array(Vec::new()),
    };
    d.set_value(key, value).ok()?;
    Some(d)
}

/// Read and fly: Ok(()) when it flew to a finite end, Err(message) for a typed error.
fn read_and_fly(d: &ProblemDoc) -> Result<(), String> {
    let p = d.validate().map_err(|e| {
        let field = e.field_name().to_string();
        let msg = e.to_string();
        assert!(
            !field.is_empty() || msg.contains(".toml"),
            "an error that names neither a field nor the file: {msg}"
        );
        msg
    })?;
    // An input error found by a flight starts with the dotted key at fault, as a problem
    // error does; a numerical failure (exit 1) need not.
    let named = |e: launchopt::sim::SimError| {
        let msg = e.to_string();
        if e.kind() == launchopt::numerics::ErrorKind::Input {
            let head = msg.split(':').next().unwrap_or("");
            assert!(
                head.contains('.') && !head.contains(' '),
                "an input error found by a flight that does not start with its key: {msg}"
            );
        }
        msg
    };
    let sim = Simulator::new(p.scenario).map_err(named)?;
    let tr = sim.run(false).map_err(named)?;
    let end = &tr.summary.end;
    assert!(
        [end.x_m, end.y_m, end.z_m, end.speed_mps]
            .iter()
            .all(|v| v.is_finite()),
        "a successful flight with a non-finite end state: {end:?}"
    );
    Ok(())
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(96)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_problem_never_panics_and_errors_name_their_field(
        which in 0usize..PROBLEMS.len(),
        pick in any::<prop::sample::Index>(),
        m in mutation(),
    ) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let doc = ProblemDoc::load(&root.join(PROBLEMS[which])).expect("bundled problem loads");
        let mut keys = Vec::new();
        // The flattened keys of the document as written (after its base overlay).
        let text = std::fs::read_to_string(root.join(PROBLEMS[which])).unwrap();
        let table: toml::Table = text.parse().unwrap();
        leaves(&table, "", &mut keys);
        keys.retain(|(k, _)| k != "base");
        prop_assume!(!keys.is_empty());
        let (key, old) = &keys[pick.index(keys.len())];
        // Monte Carlo and salvo files are read, not flown (their flights are many).
        if let Some(d) = apply(&doc, key, old, &m) {
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                if which == 3 {
                    d.validate().map(|_| ()).map_err(|e| e.to_string())
                } else {
                    read_and_fly(&d)
                }
            }));
            prop_assert!(outcome.is_ok(), "panic with {key} {m:?}");
        }
    }
}
