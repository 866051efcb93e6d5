//! One CPU for the host's lockstep thread and every thread of QEMU.
//!
//! A lockstep round trip is two hand-overs between processes that each wait for the other.
//! On two CPUs each hand-over wakes a sleeping CPU (an inter-processor interrupt and a
//! scheduler pass): on the semihosting pipes ~100 µs per round trip under load. On one CPU the
//! writer's wake-up of the reader is a plain context switch: ~20 µs. Nothing runs in parallel
//! in lockstep anyway, so nothing is lost.

use nix::sched::{CpuSet, sched_getaffinity, sched_getcpu, sched_setaffinity};
use nix::unistd::Pid;

/// The pinning of one run; the calling thread's former CPU set is restored when dropped.
pub struct CpuPin {
    former: CpuSet,
}

impl CpuPin {
    /// Pin the calling thread and every thread of process `pid` (QEMU, started and past its
    /// set-up, so that its threads exist) to the CPU this thread runs on. `None` where the
    /// system refuses (the run then goes on unpinned, only slower).
    pub fn new(pid: u32) -> Option<Self> {
        let this = Pid::from_raw(0);
        let former = sched_getaffinity(this).ok()?;
        let mut one = CpuSet::new();
        one.set(sched_getcpu().ok()?).ok()?;
        let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).ok()?;
        for task in tasks.flatten() {
            if let Some(tid) = task.file_name().to_str().and_then(|t| t.parse().ok()) {
                // A thread that ended meanwhile cannot be pinned and needs not be.
                let _ = sched_setaffinity(Pid::from_raw(tid), &one);
            }
        }
        sched_setaffinity(this, &one).ok()?;
        Some(Self { former })
    }
}

impl Drop for CpuPin {
    fn drop(&mut self) {
        let _ = sched_setaffinity(Pid::from_raw(0), &self.former);
    }
}
