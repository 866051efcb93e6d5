//! The live view in the terminal: crossterm on stderr, drawn and fed keys by its own thread.
//!
//! The streaming loop only locks the view to take a request or hand it a row (microseconds);
//! drawing, and writing the frame to a terminal that may sit at the end of a slow SSH link,
//! happen on the UI thread, so a stalled terminal cannot delay a measurement.
//!
//! The UI is on **stderr**: stdout carries the command's summary line (and may be redirected
//! to a file), stderr is the terminal the person watches; nothing here writes to stdout. The terminal is restored (raw mode
//! off, main screen back, cursor shown) when the [`LiveTerminal`] is finished or dropped, on
//! an error of the UI thread, and by a panic hook before any panic message is printed.

use std::io::{self, IsTerminal, Stderr};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, Once, TryLockError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossterm::event::{self, Event, KeyEventKind};
use crossterm::terminal::{EnterAlternateScreen, LeaveAlternateScreen};
use crossterm::{cursor, execute, terminal};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

use super::view::LiveView;
use crate::pil::console::{Console, Notice, Request};
use crate::pil::stream::Telemetry;

/// The view is redrawn this often (and at once after a key).
pub const REDRAW_EVERY: Duration = Duration::from_millis(100);

/// Longest the UI thread waits for a key before it looks at the clock and the stop flag.
pub const POLL_EVERY: Duration = Duration::from_millis(25);

/// Whether this process has the terminal in raw mode on the alternate screen.
static ACTIVE: AtomicBool = AtomicBool::new(false);
static HOOK: Once = Once::new();

/// Held while a frame is written and while the terminal is given back, so no frame lands on
/// the main screen after it.
static OUTPUT: Mutex<()> = Mutex::new(());

/// [`OUTPUT`], waiting at most 200 ms (a panic inside a draw holds it; a terminal that does
/// not read blocks the draw holding it): `None` after that.
fn lock_output() -> Option<MutexGuard<'static, ()>> {
    let start = Instant::now();
    loop {
        match OUTPUT.try_lock() {
            Ok(guard) => return Some(guard),
            Err(TryLockError::Poisoned(poisoned)) => return Some(poisoned.into_inner()),
            Err(TryLockError::WouldBlock) if start.elapsed() < Duration::from_millis(200) => {
                std::thread::sleep(Duration::from_millis(1));
            }
            Err(TryLockError::WouldBlock) => return None,
        }
    }
}

/// Raw mode off, main screen back, cursor shown; once however often it is called.
fn restore() {
    let _output = lock_output();
    if ACTIVE.swap(false, Ordering::SeqCst) {
        let _ = terminal::disable_raw_mode();
        let _ = execute!(io::stderr(), LeaveAlternateScreen, cursor::Show);
    }
}

/// A panic anywhere restores the terminal before its message is printed (once per process;
/// the previous hook then runs as before).
fn install_panic_hook() {
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore();
            previous(info);
        }));
    });
}

struct Shared {
    view: Mutex<LiveView>,
    quit: AtomicBool,
}

impl Shared {
    /// The view, also after a panic of the other thread while it held the lock.
    fn view(&self) -> MutexGuard<'_, LiveView> {
        self.view
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// The [`LiveView`] in this terminal for the length of a run. As a
/// [`Console`](crate::pil::console::Console) it hands the view the telemetry and notices and
/// takes its requests; if the UI thread fails (the terminal went away, a panic), the next
/// request is [`Request::Stop`], so a run never goes on unwatched.
pub struct LiveTerminal {
    shared: Arc<Shared>,
    ui: Option<JoinHandle<io::Result<()>>>,
    /// The Stop for a failed UI was handed out.
    stop_sent: bool,
}

impl LiveTerminal {
    /// Take over the terminal on stderr (raw mode, alternate screen, cursor hidden) and start
    /// the UI thread. Fails, leaving the terminal as it was, if stderr is not a terminal.
    pub fn start(view: LiveView) -> io::Result<Self> {
        let stderr = io::stderr();
        if !stderr.is_terminal() {
            return Err(io::Error::new(
                io::ErrorKind::Unsupported,
                "the live view needs a terminal on stderr",
            ));
        }
        install_panic_hook();
        ACTIVE.store(true, Ordering::SeqCst);
        let setup = (|| {
            terminal::enable_raw_mode()?;
            // (Not `Terminal::clear`: it asks the cursor position on stdout, the summary's.)
            execute!(
                io::stderr(),
                EnterAlternateScreen,
                cursor::Hide,
                terminal::Clear(terminal::ClearType::All)
            )?;
            Terminal::new(CrosstermBackend::new(stderr))
        })();
        let terminal = match setup {
            Ok(t) => t,
            Err(e) => {
                restore();
                return Err(e);
            }
        };
        let shared = Arc::new(Shared {
            view: Mutex::new(view),
            quit: AtomicBool::new(false),
        });
        let ui = std::thread::Builder::new().name("live-view".into()).spawn({
            let shared = Arc::clone(&shared);
            move || {
                let result = ui_loop(&shared, terminal);
                restore();
                result
            }
        });
        let ui = match ui {
            Ok(ui) => ui,
            Err(e) => {
                restore();
                return Err(e);
            }
        };
        Ok(Self {
            shared,
            ui: Some(ui),
            stop_sent: false,
        })
    }

    /// Stop the UI thread and give the terminal back: the view as it ended (its parameter
    /// table as the board confirmed it, its state), and the UI thread's error if it failed.
    pub fn finish(mut self) -> (LiveView, io::Result<()>) {
        let result = self.stop_ui();
        (self.shared.view().clone(), result)
    }

    /// A copy of the view now (for a summary, or a test).
    pub fn snapshot(&self) -> LiveView {
        self.shared.view().clone()
    }

    fn stop_ui(&mut self) -> io::Result<()> {
        self.shared.quit.store(true, Ordering::SeqCst);
        let result = match self.ui.take() {
            Some(ui) => ui
                .join()
                .unwrap_or_else(|_| Err(io::Error::other("the live view's thread panicked"))),
            None => Ok(()),
        };
        restore();
        result
    }

    /// Whether the UI thread ended by itself (an error or a panic).
    fn ui_failed(&self) -> bool {
        self.ui.as_ref().is_some_and(|ui| ui.is_finished())
    }
}

impl Drop for LiveTerminal {
    fn drop(&mut self) {
        let _ = self.stop_ui();
    }
}

impl Console for LiveTerminal {
    fn next_request(&mut self, period: usize) -> Option<Request> {
        if let Some(request) = self.shared.view().next_request(period) {
            return Some(request);
        }
        if !self.stop_sent && self.ui_failed() {
            self.stop_sent = true;
            return Some(Request::Stop);
        }
        None
    }

    fn telemetry(&mut self, row: &Telemetry) {
        self.shared.view().telemetry(row);
    }

    fn notice(&mut self, notice: &Notice) {
        self.shared.view().notice(notice);
    }
}

/// The UI thread: keys as they come, a redraw every [`REDRAW_EVERY`] and after each key,
/// until told to quit.
fn ui_loop(shared: &Shared, mut terminal: Terminal<CrosstermBackend<Stderr>>) -> io::Result<()> {
    let mut last_draw: Option<Instant> = None;
    let mut dirty = true;
    while !shared.quit.load(Ordering::SeqCst) {
        let due = last_draw.map_or(Duration::ZERO, |at| {
            REDRAW_EVERY.saturating_sub(at.elapsed())
        });
        if event::poll(due.min(POLL_EVERY))? {
            match event::read()? {
                Event::Key(key) if key.kind != KeyEventKind::Release => {
                    shared.view().key(key);
                    dirty = true;
                }
                Event::Resize(..) => dirty = true,
                _ => {}
            }
        }
        if dirty || last_draw.is_none_or(|at| at.elapsed() >= REDRAW_EVERY) {
            // Copy under the lock, draw without it.
            let view = shared.view().clone();
            let _output = lock_output();
            if !ACTIVE.load(Ordering::SeqCst) {
                // Given back (a panic elsewhere): draw no more.
                break;
            }
            terminal.draw(|frame| view.draw(frame))?;
            last_draw = Some(Instant::now());
            dirty = false;
        }
    }
    Ok(())
}
