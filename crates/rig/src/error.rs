//! The one error type of the crate: a one-line message that names the key.

/// Why a rig file was rejected: one line, naming the file (if known) and the key.
///
/// ```
/// use twinrotor_rig::Rig;
///
/// let err = Rig::from_toml_named("kind = \"quad\"", "my.toml").unwrap_err();
/// assert_eq!(err.to_string(), "my.toml: kind = \"quad\": expected \"trms\" or \"tras\"");
/// assert_eq!(String::from(err.clone()), err.message());
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RigError {
    message: String,
}

impl RigError {
    /// An error with this message.
    pub(crate) fn new(message: impl Into<String>) -> Self {
        // One line, whatever the source said.
        let message: String = message.into();
        let message = message.split_whitespace().collect::<Vec<_>>().join(" ");
        Self { message }
    }

    /// The same error with `origin: ` in front.
    pub(crate) fn at(self, origin: Option<&str>) -> Self {
        match origin {
            Some(o) => Self::new(format!("{o}: {}", self.message)),
            None => self,
        }
    }

    /// The message (also the `Display` text).
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl std::fmt::Display for RigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for RigError {}

impl From<RigError> for String {
    fn from(e: RigError) -> Self {
        e.message
    }
}
