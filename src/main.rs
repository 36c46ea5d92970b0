//! The `boomsim` command line: clap for the arguments, anyhow for the errors, one file per
//! subcommand under `cli/`.

mod cli;

fn main() -> std::process::ExitCode {
    // Like every Unix filter: end quietly when the reader of our output goes away
    // (`boomsim presets | head`), instead of panicking on a broken pipe.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    match cli::run() {
        // 0, or 3 for a `check` whose verdict is FAIL (cli::EXIT_CHECK_FAILED).
        Ok(code) => code,
        Err(e) => {
            // Every error (bad input, refused work, I/O) is status 1; clap exits 2 on a usage
            // error before we get here.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
