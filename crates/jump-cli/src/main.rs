//! `jump`: optimise, simulate, sweep and benchmark muscle-driven jumps.
//!
//! The binary is thin: `main` calls [`run`], prints the whole error chain and maps failures to
//! exit codes (0 success, 1 failure, 2 bad input: model file, flags, parameters, a run folder
//! in use; 130 and 143 for a `jump optimize` or `jump sweep` stopped by SIGINT or SIGTERM). Standard output closed early (`jump models | head -1`) ends the program quietly
//! instead of panicking.

/// `println!` that returns a [`StdoutError`] instead of panicking when stdout is closed; use
/// with `?` inside a function returning `anyhow::Result`. Defined before the modules so
/// that they all see it.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*).map_err($crate::StdoutError)
    }};
}

/// `eprintln!` that ignores a closed or failing stderr (`jump ... 2>&1 | head -1`) instead of
/// panicking: a diagnostic that cannot be shown must not abort the run.
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr().lock(), $($arg)*);
    }};
}

mod bench_cmd;
mod builtin;
mod cli;
mod export;
mod json_input;
mod models_cmd;
mod optimize_cmd;
mod progress;
mod result_json;
mod settings;
mod signals;
mod simulate_cmd;
mod sweep_case;
mod sweep_cmd;
mod sweep_plan;
mod trajectory;
mod view_cmd;

use clap::Parser;
use std::process::ExitCode;

/// An error in what the user gave (flags, files): exit code 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Writing to standard output failed (e.g. the reader of a pipe went away).
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// `x` with `decimals` decimals, without the sign of a negative zero: `-0.0001` prints as
/// `0.000`, not `-0.000`.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Like [`fixed`] with an explicit sign (`+0.000` for a negative zero).
pub fn signed(x: f64, decimals: usize) -> String {
    let s = fixed(x, decimals);
    if s.starts_with('-') {
        s
    } else {
        format!("+{s}")
    }
}

/// The command's work; `Some(signal)` if a signal stopped it (its exit code is then 128 + the
/// signal's number).
fn run() -> anyhow::Result<Option<signals::StopSignal>> {
    let cli = cli::Cli::parse();
    match cli.command {
        cli::Command::Optimize(a) => optimize_cmd::run(a),
        cli::Command::Simulate(a) => simulate_cmd::run(a).map(|()| None),
        cli::Command::Sweep(a) => sweep_cmd::run(a),
        cli::Command::Bench(a) => bench_cmd::run(a).map(|()| None),
        cli::Command::Models(a) => models_cmd::run(&a.models).map(|()| None),
        cli::Command::View(a) => view_cmd::run(a).map(|()| None),
    }
}

fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<UsageError>()
            || c.is::<strand_sim::ModelError>()
            || c.is::<export::RunDirError>()
            || c.is::<export::LockError>()
            || c.downcast_ref::<jump_opt::journal::JournalError>()
                .is_some_and(|j| matches!(j, jump_opt::journal::JournalError::Parse { .. }))
    })
}

fn main() -> ExitCode {
    match run() {
        Ok(None) => ExitCode::SUCCESS,
        Ok(Some(signal)) => ExitCode::from(signal.exit_code()),
        // The reader of our output went away (`| head`): nothing left to tell it.
        Err(e)
            if e.chain().any(|c| {
                c.downcast_ref::<StdoutError>()
                    .is_some_and(|s| s.0.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::SUCCESS
        }
        Err(e) => {
            errln!("error: {e}");
            for cause in e.chain().skip(1) {
                errln!("  caused by: {cause}");
            }
            if is_input_error(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        crate::cli::Cli::command().debug_assert();
    }
}
