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
            eprintln!("error: {}", message_once(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined with ": ", each said once: a cause whose text the message
/// already holds (an error that shows its source in its own text and also chains it, as
/// `path: OS error` over the OS error) is left out, so no message is printed twice.
fn message_once(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if text.is_empty() || out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::message_once;

    #[derive(Debug, thiserror::Error)]
    #[error("out/route.json: {source}")]
    struct Shows {
        #[source]
        source: std::io::Error,
    }

    #[test]
    fn a_cause_already_in_the_message_is_said_once() {
        let io = std::io::Error::other("Is a directory (os error 21)");
        let e = anyhow::Error::new(Shows { source: io }).context("drive: writing the route");
        assert_eq!(
            message_once(&e),
            "drive: writing the route: out/route.json: Is a directory (os error 21)"
        );
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(message_once(&plain), "outer: inner");
    }
}
