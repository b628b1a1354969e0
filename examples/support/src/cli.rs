//! The command line every example and tool shares: [`lexopt`] reads the options, these helpers turn its
//! values into numbers and methods with one-line errors, and [`Cli::fail`] prints such an error
//! and exits with code 2 (`--help` prints the example's usage and exits 0).

use std::io::Write as _;
use std::process::exit;
use std::str::FromStr;

use bevy_ips::prelude::DetectionMethod;
pub use lexopt::prelude::*;

/// One example's command line: its name (for messages), its usage text and the parser.
pub struct Cli {
    /// The example's name.
    pub name: &'static str,
    usage: String,
    /// The options, read one at a time.
    pub parser: lexopt::Parser,
}

impl Cli {
    /// The process's command line, for the example `name` whose `--help` prints `usage`.
    pub fn from_env(name: &'static str, usage: impl Into<String>) -> Self {
        Self {
            name,
            usage: usage.into(),
            parser: lexopt::Parser::from_env(),
        }
    }

    /// The next option, or `None` at the end. `--help` prints the usage and exits 0; anything
    /// that is not an option (a stray value) exits 2.
    pub fn next_arg(&mut self) -> Option<lexopt::Arg<'_>> {
        match self.parser.next() {
            Ok(Some(Long("help"))) | Ok(Some(Short('h'))) => {
                // A closed pipe (`--help | head`) is not an error worth a panic.
                let _ = writeln!(std::io::stdout(), "{}", self.usage.trim_end());
                exit(0)
            }
            Ok(arg) => arg,
            Err(e) => fail(self.name, e),
        }
    }

    /// The value of option `flag` parsed as a `T`, or exit 2 naming the flag and the value.
    pub fn value<T: FromStr>(&mut self, flag: &str) -> T {
        let raw = self.raw(flag);
        raw.parse()
            .unwrap_or_else(|_| self.fail(format!("--{flag}: '{raw}' is not a valid value")))
    }

    /// The value of option `flag` as a string.
    pub fn raw(&mut self, flag: &str) -> String {
        match self.parser.value() {
            Ok(v) => v
                .into_string()
                .unwrap_or_else(|v| self.fail(format!("--{flag}: {v:?} is not UTF-8"))),
            Err(e) => self.fail(e),
        }
    }

    /// A number that must be finite and greater than zero, and at most `max`.
    pub fn positive(&mut self, flag: &str, max: f64) -> f64 {
        let raw = self.raw(flag);
        match raw.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 && v <= max => v,
            _ => self.fail(format!(
                "--{flag}: '{raw}' must be a number greater than 0 and at most {max}"
            )),
        }
    }

    /// A number in `min..=max` (both finite and positive): a rate or a size with a floor below
    /// which the run would not be meaningful (e.g. a tick longer than `Duration` can hold).
    pub fn in_range(&mut self, flag: &str, min: f64, max: f64) -> f64 {
        let raw = self.raw(flag);
        match raw.parse::<f64>() {
            Ok(v) if v.is_finite() && (min..=max).contains(&v) => v,
            _ => self.fail(format!(
                "--{flag}: '{raw}' must be a number from {min} to {max}"
            )),
        }
    }

    /// A whole number from 0 to `max` (a count of steps or frames: each is kept or timed, so a
    /// count past `max` would not fit in memory).
    pub fn count(&mut self, flag: &str, max: u64) -> u64 {
        let raw = self.raw(flag);
        match raw.parse::<u64>() {
            Ok(v) if v <= max => v,
            _ => self.fail(format!(
                "--{flag}: '{raw}' must be a whole number from 0 to {max}"
            )),
        }
    }

    /// A detection method by name.
    pub fn method(&mut self, flag: &str) -> DetectionMethod {
        let raw = self.raw(flag);
        DetectionMethod::from_name(&raw).unwrap_or_else(|| {
            let known: Vec<&str> = DetectionMethod::ALL.iter().map(|m| m.name()).collect();
            self.fail(format!(
                "unknown method '{raw}' (known: {})",
                known.join(", ")
            ))
        })
    }

    /// Reports an unexpected argument and exits 2.
    pub fn unexpected(&self, arg: lexopt::Arg<'_>) -> ! {
        self.fail(arg.unexpected())
    }

    /// Prints `<name>: <message>` on one line to stderr and exits with code 2.
    pub fn fail(&self, message: impl std::fmt::Display) -> ! {
        fail(self.name, message)
    }
}

/// Prints `<name>: <message>` on one line to stderr and exits with code 2.
pub fn fail(name: &str, message: impl std::fmt::Display) -> ! {
    let line = message.to_string().replace('\n', " ");
    eprintln!("{name}: {line}");
    exit(2)
}
