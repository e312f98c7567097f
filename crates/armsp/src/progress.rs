//! Progress of long runs on stderr: a bar on a terminal, and on anything else (a Slurm log, a
//! Kubernetes pod log, a pipe) one line at a modest rate, so that a log shows a run is alive
//! without filling with carriage returns.
//!
//! The line rate is one every [`DEFAULT_INTERVAL_S`] seconds, or `ARMSP_PROGRESS_INTERVAL_S`
//! (a number of seconds ≥ 0; `off` for none); a last line gives the run's duration unless it
//! ended within a second. Progress never goes to stdout, which carries the results.

use std::io::IsTerminal as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Seconds between two progress lines on a non-terminal stderr.
pub const DEFAULT_INTERVAL_S: f64 = 30.0;

/// Counts finished units of a run and reports them.
pub struct Progress {
    mode: Mode,
}

enum Mode {
    Hidden,
    Bar(ProgressBar),
    Lines(Lines),
}

struct Lines {
    label: String,
    unit: String,
    total: u64,
    done: AtomicU64,
    start: Instant,
    every: Duration,
    last: Mutex<Instant>,
}

impl Progress {
    /// Reports nothing (library use and tests).
    pub fn hidden() -> Self {
        Self { mode: Mode::Hidden }
    }

    /// Progress of `total` units (`unit`, plural, e.g. "missions") of the run `label`: a bar
    /// when stderr is a terminal, lines otherwise (see the module documentation).
    pub fn stderr(label: &str, total: u64, unit: &str) -> Self {
        if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(&format!(
                    "{label}: {{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left)"
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            return Self {
                mode: Mode::Bar(bar),
            };
        }
        match interval_from_env() {
            None => Self::hidden(),
            Some(every) => Self::lines(label, total, unit, every),
        }
    }

    /// Line progress with a given interval, whatever stderr is.
    pub fn lines(label: &str, total: u64, unit: &str, every: Duration) -> Self {
        let start = Instant::now();
        Self {
            mode: Mode::Lines(Lines {
                label: label.to_string(),
                unit: unit.to_string(),
                total,
                done: AtomicU64::new(0),
                start,
                every,
                last: Mutex::new(start),
            }),
        }
    }

    /// One more unit finished (from any thread).
    pub fn inc(&self) {
        match &self.mode {
            Mode::Hidden => {}
            Mode::Bar(b) => b.inc(1),
            Mode::Lines(l) => {
                let done = l.done.fetch_add(1, Ordering::Relaxed) + 1;
                let now = Instant::now();
                let mut last = l
                    .last
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                if done < l.total && now.duration_since(*last) >= l.every {
                    *last = now;
                    eprintln!("{}", l.line(done, now));
                }
            }
        }
    }

    /// The run is over: the bar is cleared; in line mode a last line says how long it took.
    pub fn finish(&self) {
        match &self.mode {
            Mode::Hidden => {}
            Mode::Bar(b) => b.finish_and_clear(),
            Mode::Lines(l) => {
                // A run that ended within a second and printed nothing stays silent.
                let last = *l
                    .last
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                if last == l.start && l.start.elapsed() < Duration::from_secs(1) {
                    return;
                }
                let done = l.done.load(Ordering::Relaxed);
                eprintln!(
                    "{}: {done}/{} {} done in {:.1} s",
                    l.label,
                    l.total,
                    l.unit,
                    l.start.elapsed().as_secs_f64()
                );
            }
        }
    }
}

impl Lines {
    fn line(&self, done: u64, now: Instant) -> String {
        let elapsed = now.duration_since(self.start).as_secs_f64();
        let left = if done > 0 {
            format!(
                ", about {:.0} s left",
                elapsed / done as f64 * (self.total - done) as f64
            )
        } else {
            String::new()
        };
        format!(
            "{}: {done}/{} {} after {elapsed:.0} s{left}",
            self.label, self.total, self.unit
        )
    }
}

/// The line interval: `ARMSP_PROGRESS_INTERVAL_S` when set (`off` → `None`), else the default.
/// A value that is not a number ≥ 0 is ignored with a warning (progress is not worth failing a
/// cluster job for).
fn interval_from_env() -> Option<Duration> {
    match std::env::var("ARMSP_PROGRESS_INTERVAL_S") {
        Err(_) => Some(Duration::from_secs_f64(DEFAULT_INTERVAL_S)),
        Ok(v) if v.trim().eq_ignore_ascii_case("off") => None,
        Ok(v) => match v.trim().parse::<f64>() {
            Ok(s) if s.is_finite() && s >= 0.0 => Some(Duration::from_secs_f64(s)),
            _ => {
                eprintln!(
                    "warning: ARMSP_PROGRESS_INTERVAL_S=`{v}` is not a number of seconds ≥ 0 \
                     (or `off`); using {DEFAULT_INTERVAL_S} s"
                );
                Some(Duration::from_secs_f64(DEFAULT_INTERVAL_S))
            }
        },
    }
}
