//! The one error type of the crate: a one-line message that names the key, or the file that
//! could not be read.

use crate::bounded::ReadError;

/// Why a rig file was rejected: one line, naming the file (if known) and the key.
///
/// ```
/// use twinrotor_rig::Rig;
///
/// let err = Rig::from_toml_named("kind = \"quad\"", "my.toml").unwrap_err();
/// assert_eq!(err.to_string(), "my.toml: kind = \"quad\": expected \"trms\" or \"tras\"");
/// assert_eq!(err.message(), err.to_string());
/// ```
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// A key or value was rejected: the one-line reason, naming the file (if known) and the key.
    #[error("{0}")]
    Invalid(String),
    /// The file could not be read (missing, larger than its limit, not UTF-8).
    #[error(transparent)]
    Read(#[from] ReadError),
}

impl RigError {
    /// An error with this message.
    pub(crate) fn new(message: impl Into<String>) -> Self {
        // One line, whatever the source said.
        let message: String = message.into();
        Self::Invalid(message.split_whitespace().collect::<Vec<_>>().join(" "))
    }

    /// The same error with `origin: ` in front (a read error names its file already).
    pub(crate) fn at(self, origin: Option<&str>) -> Self {
        match (self, origin) {
            (Self::Invalid(message), Some(o)) => Self::new(format!("{o}: {message}")),
            (other, _) => other,
        }
    }

    /// The message (also the `Display` text).
    pub fn message(&self) -> String {
        self.to_string()
    }
}

/// Two errors are equal when they say the same: the message is what a rig error is (the
/// operating system's error inside a read error has no equality of its own).
impl PartialEq for RigError {
    fn eq(&self, other: &Self) -> bool {
        self.message() == other.message()
    }
}

impl Eq for RigError {}

impl From<RigError> for String {
    fn from(e: RigError) -> Self {
        e.message()
    }
}
