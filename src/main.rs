//! `handarm`: the desktop explorer of the hand-arm vibration model (see
//! [`app`]). `handarm --help` lists the options.

use std::process::ExitCode;

use clap::Parser;
mod app;

use app::cli::Args;
use app::window;

fn main() -> ExitCode {
    // clap prints --help and its own errors (exit code 2) itself.
    let args = Args::parse();
    // Without a valid XDG_RUNTIME_DIR (a container, Xvfb in CI) Mesa's
    // Vulkan layer prints libwayland's complaint twice: run again with a
    // private one (`handarm::runtime_dir`).
    if let Some(code) = handarm::runtime_dir::rerun_with_private_dir() {
        return code;
    }
    match args.into_start() {
        Ok((state, chrome, opts)) => match window::run(state, chrome, opts) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
