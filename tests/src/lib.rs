//! Workspace-level integration tests live in `tests/tests/`; this library holds what several of
//! them share.

use std::process::{Command, Stdio};

/// Panics with the fix when `qemu-system-arm` is missing (the QEMU tests fail, never skip).
pub fn require_qemu() {
    let found = Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    assert!(
        found,
        "qemu-system-arm is not installed: the PIL tests need it (Debian/Ubuntu: apt-get \
         install qemu-system-arm)"
    );
}
