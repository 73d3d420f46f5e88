//! The kinds of failure and their exit codes.

use std::fmt;

/// A failure of a command: bad input (exit 2) or anything else (exit 1).
#[derive(Debug)]
pub enum Failure {
    /// A bad argument or input file; the message names the file and key.
    Input(String),
    /// Any other failure (I/O, an internal error).
    Other(anyhow::Error),
    /// Stopped by a signal: 130 for SIGINT, 143 for SIGTERM (128 + the signal's number).
    Interrupted { code: u8, message: String },
}

impl Failure {
    pub fn input(msg: impl Into<String>) -> Self {
        Failure::Input(msg.into())
    }

    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Input(_) => 2,
            Failure::Other(_) => 1,
            Failure::Interrupted { code, .. } => *code,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Input(m) | Failure::Interrupted { message: m, .. } => f.write_str(m),
            // The error and its causes, each once: an error that already shows its cause (`path:
            // No space left on device`) is not followed by that cause again.
            Failure::Other(e) => {
                let mut text = e.to_string();
                for cause in e.chain().skip(1) {
                    let cause = cause.to_string();
                    if !text.contains(&cause) {
                        text = format!("{text}: {cause}");
                    }
                }
                f.write_str(&text)
            }
        }
    }
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Other(e.into())
    }
}
