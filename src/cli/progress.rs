//! Progress of a long command on stderr: indicatif's bar on a terminal; elsewhere (a pipe, a
//! log file, a scheduler's output) one plain line when the first item is done and then at most
//! one every [`PLAIN_EVERY_S`] seconds: done, total, elapsed, the estimated time left.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

/// Seconds between two plain progress lines.
pub const PLAIN_EVERY_S: f64 = 5.0;

/// A count of finished items (points, designs, samples, evaluations) towards an optional
/// total.
pub struct Progress {
    bar: ProgressBar,
    plain: Option<Plain>,
}

struct Plain {
    /// The command and the items, e.g. ("sweep", "points").
    command: &'static str,
    unit: &'static str,
    total: Option<u64>,
    start: Instant,
    done: AtomicU64,
    /// When the last line was printed (None: not yet).
    last: Mutex<Option<Instant>>,
}

impl Progress {
    /// A bar of `total` items drawn with the indicatif `template` on a terminal; plain lines
    /// "`command`: done/total `unit`, … s, about … s left" otherwise.
    pub fn new(
        command: &'static str,
        unit: &'static str,
        total: Option<u64>,
        template: &str,
    ) -> Progress {
        let bar = match total {
            Some(n) => ProgressBar::new(n),
            None => ProgressBar::new_spinner(),
        };
        bar.set_style(
            ProgressStyle::with_template(template).unwrap_or_else(|_| match total {
                Some(_) => ProgressStyle::default_bar(),
                None => ProgressStyle::default_spinner(),
            }),
        );
        let plain = (!std::io::stderr().is_terminal()).then(|| Plain {
            command,
            unit,
            total,
            start: Instant::now(),
            done: AtomicU64::new(0),
            last: Mutex::new(None),
        });
        Progress { bar, plain }
    }

    /// One more item done.
    pub fn inc(&self) {
        self.bar.inc(1);
        if let Some(p) = &self.plain {
            let done = p.done.fetch_add(1, Ordering::Relaxed) + 1;
            p.line(done, None);
        }
    }

    /// `done` items so far, with a note (e.g. the best ratio).
    pub fn at(&self, done: u64, note: Option<String>) {
        self.bar.set_position(done);
        if let Some(p) = &self.plain {
            p.done.store(done, Ordering::Relaxed);
            p.line(done, note);
        } else if let Some(n) = note {
            self.bar.set_message(n);
        }
    }

    /// A note on the work in hand (e.g. a batch's designs done): the bar's message on a
    /// terminal, a plain line with the count so far otherwise.
    pub fn note(&self, note: String) {
        match &self.plain {
            Some(p) => p.line(p.done.load(Ordering::Relaxed), Some(note)),
            None => {
                self.bar.set_message(note);
                self.bar.tick();
            }
        }
    }

    /// The bar (for a prefix or a message on a terminal).
    pub fn bar(&self) -> &ProgressBar {
        &self.bar
    }

    pub fn finish_and_clear(&self) {
        self.bar.finish_and_clear();
    }
}

impl Plain {
    /// Print a line if none was printed yet or the last is [`PLAIN_EVERY_S`] old.
    fn line(&self, done: u64, note: Option<String>) {
        let now = Instant::now();
        let Ok(mut last) = self.last.lock() else {
            return;
        };
        if last.is_some_and(|t| now.duration_since(t).as_secs_f64() < PLAIN_EVERY_S) {
            return;
        }
        *last = Some(now);
        let elapsed = now.duration_since(self.start).as_secs_f64();
        let count = match self.total {
            Some(n) => {
                let left = if done > 0 && done < n {
                    format!(
                        ", about {:.0} s left",
                        elapsed * (n - done) as f64 / done as f64
                    )
                } else {
                    String::new()
                };
                format!("{done}/{n} {}, {elapsed:.1} s{left}", self.unit)
            }
            None => format!("{done} {}, {elapsed:.1} s", self.unit),
        };
        let note = note.map(|n| format!(", {n}")).unwrap_or_default();
        eprintln!("{}: {count}{note}", self.command);
    }
}
