//! Fuzz the problem reader: any bytes as a problem file must parse and validate to a problem or
//! to a typed error naming a field or the file — never a panic.
//!
//! Run (needs a nightly toolchain and cargo-fuzz: `cargo install cargo-fuzz`):
//!
//! ```sh
//! cd fuzz && cargo +nightly fuzz run problem -- -max_total_time=300
//! ```
//!
//! Seed the corpus with the bundled problems for structure-aware starts:
//! `mkdir -p corpus/problem && cp ../problems/*.toml corpus/problem/`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../problems");
        if let Ok(doc) = launchopt::problem::ProblemDoc::parse(text, &dir, "fuzz.toml") {
            let _ = doc.validate();
        }
    }
});
