//! Shared builders for the capability tests.
#![allow(dead_code)]

use std::path::Path;

use launchopt::model::aero::Aerodynamics;
use launchopt::model::atmosphere::Atmosphere;
use launchopt::model::environment::Environment;
use launchopt::model::gravity::Gravity;
use launchopt::model::imperfection::Imperfection;
use launchopt::model::rocket::{Burn, Rocket};
use launchopt::model::thrust::ThrustCurve;
use launchopt::problem::Problem;
use nalgebra::Vector3;

pub const NONTIPOFF: &str = "problems/cochran1980_nontipoff.toml";
pub const TIPOFF: &str = "problems/cochran1980_tipoff.toml";

pub fn load(path: &str) -> Problem {
    Problem::load(Path::new(path)).expect("bundled problem is valid")
}

pub fn constant(v: f64) -> Burn {
    Burn {
        ignition: v,
        burnout: v,
    }
}

/// A rigid rocket with constant mass properties and constant thrust `f_n` from t = 0 to
/// `t_burn`, no aerodynamics; the thrust acts `arm_m` aft of the CG (CG 1 m from the nose).
pub fn vacuum_rocket(
    mass: f64,
    ix: f64,
    it: f64,
    f_n: f64,
    t_burn: f64,
    arm_m: f64,
    imperfection: Imperfection,
) -> Rocket {
    Rocket {
        mass_kg: constant(mass),
        inertia_axial_kgm2: constant(ix),
        inertia_transverse_kgm2: constant(it),
        cg_from_nose_m: constant(1.0),
        thrust_point_from_nose_m: 1.0 + arm_m,
        nozzle_exit_from_nose_m: 1.0 + arm_m,
        length_m: 2.0 + arm_m,
        thrust: ThrustCurve::new("thrust", vec![0.0, t_burn], vec![f_n, f_n])
            .expect("valid thrust"),
        aero: Aerodynamics::none(),
        imperfection,
        jet_damping: false,
        pressure_thrust: None,
        parachute: None,
        staging: None,
        mass_history: None,
        tvc: None,
    }
}

pub fn vacuum() -> Environment {
    Environment {
        atmosphere: Atmosphere::Constant {
            density_kgm3: 1.225,
            temperature_k: 288.15,
        },
        wind_mps: Vector3::zeros(),
        gravity: Gravity::None,
        pivot_height_m: 0.0,
        ground: Default::default(),
        earth_rotation_radps: None,
    }
}

/// A child's stderr read on a thread: [`Stderr::wait_for`] blocks until a line starts with a
/// prefix (the command's first plain progress line: the ready signal of the signal tests, never
/// a fixed sleep); [`Stderr::text`] is everything read so far.
pub struct Stderr {
    text: std::sync::Arc<std::sync::Mutex<String>>,
    lines: std::sync::mpsc::Receiver<String>,
}

impl Stderr {
    pub fn of(child: &mut std::process::Child) -> Stderr {
        use std::io::BufRead;
        let pipe = child.stderr.take().expect("stderr piped");
        let text = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let (tx, rx) = std::sync::mpsc::channel();
        let keep = text.clone();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(pipe).lines().map_while(Result::ok) {
                keep.lock().unwrap().push_str(&format!("{line}\n"));
                let _ = tx.send(line);
            }
        });
        Stderr { text, lines: rx }
    }

    /// Wait (at most 120 s, a loaded machine) for a line starting with `prefix`.
    pub fn wait_for(&self, prefix: &str) {
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.starts_with(prefix) => return,
                Ok(_) => {}
                Err(_) => panic!("no line starting with {prefix:?}: {}", self.text()),
            }
        }
    }

    pub fn text(&self) -> String {
        self.text.lock().unwrap().clone()
    }
}

/// Send `signal` to a running child and wait for it to exit (at most 10 s): its exit status
/// and how long it took after the signal.
#[cfg(unix)]
pub fn signal_and_wait(
    child: &mut std::process::Child,
    signal: i32,
) -> (std::process::ExitStatus, std::time::Duration) {
    use std::time::{Duration, Instant};
    assert!(
        child.try_wait().unwrap().is_none(),
        "finished before the signal"
    );
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: sending a signal to our own child process.
    assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
    let sent = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return (s, sent.elapsed());
        }
        assert!(
            sent.elapsed() < Duration::from_secs(10),
            "no exit 10 s after the signal"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Every file of an output directory with its bytes, sorted by name (for byte-identity checks).
pub fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Run a Monte Carlo command (`run` adds the output flags) with 1 and 2 threads and as
/// `shards` shard processes merged, assert that the three output sets are byte-identical, and
/// return the one-thread set with the shard files' paths.
pub fn threads_and_shards_agree(
    dir: &Path,
    shards: usize,
    run: &dyn Fn(&[&str]),
) -> (Vec<(String, Vec<u8>)>, Vec<String>) {
    run(&["--threads", "1", "--out", dir.join("one").to_str().unwrap()]);
    run(&["--threads", "2", "--out", dir.join("two").to_str().unwrap()]);
    let one = files_of(&dir.join("one"));
    assert_eq!(one, files_of(&dir.join("two")), "1 and 2 threads differ");
    let mut files = Vec::new();
    for k in 0..shards {
        let f = dir.join(format!("s{k}.json"));
        run(&[
            "--shard",
            &format!("{k}/{shards}"),
            "--out",
            f.to_str().unwrap(),
        ]);
        files.push(f.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged");
    assert_cmd::Command::cargo_bin("launchopt")
        .unwrap()
        .args(["merge", merged.to_str().unwrap()])
        .args(&files)
        .assert()
        .success();
    assert_eq!(
        one,
        files_of(&merged),
        "one process and merged shards differ"
    );
    (one, files)
}
