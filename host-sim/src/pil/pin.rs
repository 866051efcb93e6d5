//! One CPU for the host's lockstep thread and every thread of QEMU.
//!
//! A lockstep round trip is two hand-overs between processes that each wait for the other.
//! On two CPUs each hand-over wakes a sleeping CPU (an inter-processor interrupt and a
//! scheduler pass): on the semihosting pipes ~100 µs per round trip under load. On one CPU the
//! writer's wake-up of the reader is a plain context switch: ~20 µs. Nothing runs in parallel
//! in lockstep anyway, so nothing is lost.
//!
//! Runs of one process in parallel (the PIL tests' threads) get different CPUs while there
//! are enough: each pin takes the allowed CPU with the fewest pins of this process on it
//! (the thread's own CPU on a tie), so two runs on two cores do not share one.

use std::sync::Mutex;

use nix::sched::{CpuSet, sched_getaffinity, sched_getcpu, sched_setaffinity};
use nix::unistd::Pid;

/// Live pins of this process per CPU (index: CPU number).
static PINS: Mutex<Vec<usize>> = Mutex::new(Vec::new());

/// The pinning of one run; the calling thread's former CPU set is restored when dropped.
pub struct CpuPin {
    former: CpuSet,
    cpu: usize,
}

impl CpuPin {
    /// Pin the calling thread and every thread of process `pid` (QEMU, started and past its
    /// set-up, so that its threads exist) to one CPU: of the CPUs this thread may use, the one
    /// with the fewest other pins of this process. `None` where the system refuses (the run
    /// then goes on unpinned, only slower).
    pub fn new(pid: u32) -> Option<Self> {
        let pin = Self::this_thread()?;
        let mut one = CpuSet::new();
        one.set(pin.cpu).ok()?;
        let tasks = std::fs::read_dir(format!("/proc/{pid}/task")).ok()?;
        for task in tasks.flatten() {
            if let Some(tid) = task.file_name().to_str().and_then(|t| t.parse().ok()) {
                // A thread that ended meanwhile cannot be pinned and needs not be.
                let _ = sched_setaffinity(Pid::from_raw(tid), &one);
            }
        }
        Some(pin)
    }

    /// Pin the calling thread alone (the CPU chosen as by [`Self::new`]); processes it starts
    /// inherit the CPU, so that e.g. a `pil` child process pins its QEMU there too.
    pub fn this_thread() -> Option<Self> {
        let this = Pid::from_raw(0);
        let former = sched_getaffinity(this).ok()?;
        let own = sched_getcpu().ok();
        let mut pins = PINS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let cpu = (0..CpuSet::count())
            .filter(|&c| former.is_set(c).unwrap_or(false))
            .min_by_key(|&c| (pins.get(c).copied().unwrap_or(0), Some(c) != own))?;
        let mut one = CpuSet::new();
        one.set(cpu).ok()?;
        sched_setaffinity(this, &one).ok()?;
        if pins.len() <= cpu {
            pins.resize(cpu + 1, 0);
        }
        if let Some(n) = pins.get_mut(cpu) {
            *n += 1;
        }
        Some(Self { former, cpu })
    }
}

impl Drop for CpuPin {
    fn drop(&mut self) {
        let _ = sched_setaffinity(Pid::from_raw(0), &self.former);
        let mut pins = PINS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(n) = pins.get_mut(self.cpu) {
            *n = n.saturating_sub(1);
        }
    }
}

/// Run `jobs` on as many threads as there are CPUs, each thread pinned to a CPU of its own
/// (the processes a job starts inherit it); the results in the order of `jobs`. For tests
/// whose runs wait on each other in lockstep: two runs on two cores take the time of one.
///
/// Panics if a job panicked.
pub fn in_parallel<T: Send>(jobs: Vec<Box<dyn FnOnce() -> T + Send + '_>>) -> Vec<T> {
    let n = jobs.len();
    let workers = std::thread::available_parallelism()
        .map_or(1, |c| c.get())
        .min(n)
        .max(1);
    let queue = Mutex::new(jobs.into_iter().enumerate().collect::<Vec<_>>());
    let results = Mutex::new(Vec::with_capacity(n));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let _pin = CpuPin::this_thread();
                loop {
                    let next = queue.lock().unwrap_or_else(|p| p.into_inner()).pop();
                    let Some((i, job)) = next else { break };
                    let result = job();
                    results
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .push((i, result));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|p| p.into_inner());
    assert_eq!(results.len(), n, "a job panicked");
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}
