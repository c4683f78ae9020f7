//! Running long work with the GIL released, interruptible by Ctrl-C where the work reports
//! progress.
//!
//! The work runs on a scoped worker thread; the calling thread releases the GIL and waits
//! for it, taking the GIL back every [`POLL`] to run Python's signal handlers
//! (`PyErr_CheckSignals`, which acts on the main thread only). When a handler raises (Ctrl-C
//! raises `KeyboardInterrupt`), the [`Cancel`] flag is set; the work's progress callbacks
//! call [`Cancel::check`], which then unwinds the work (a panic with the private payload
//! [`Interrupted`], silent, caught here); the exception is raised once the worker has
//! stopped. Work without progress callbacks runs to its end first. Any other panic is
//! caught here too and raised as `RuntimeError` — none reaches Python as a crash.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::sync::{Arc, Once};
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;

/// How often the waiting thread checks for signals.
const POLL: Duration = Duration::from_millis(100);

/// Stack of the worker thread: that of a main thread, as the command line has.
const STACK_BYTES: usize = 8 << 20;

/// The payload of the unwinding that stops interrupted work.
struct Interrupted;

/// A request to stop, shared between the waiting thread and the work.
#[derive(Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// Stops the work (unwinds to [`run_interruptible`]) when a stop was asked for; call it
    /// from progress callbacks, between steps.
    pub fn check(&self) {
        if self.0.load(Ordering::Relaxed) {
            std::panic::panic_any(Interrupted);
        }
    }
}

/// Installs (once) a panic hook that stays silent for [`Interrupted`] and hands every
/// other panic to the hook there was before.
fn quiet_interrupts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !info.payload().is::<Interrupted>() {
                previous(info);
            }
        }));
    });
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// Runs `work` on a worker thread with the GIL released; see the module docs. Returns its
/// value, `KeyboardInterrupt` (or whatever a signal handler raised) after Ctrl-C, or
/// `RuntimeError` for a panic.
pub fn run_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Cancel) -> T + Send,
{
    quiet_interrupts();
    let cancel = Cancel::default();
    let (outcome, signal) = py.detach(|| {
        std::thread::scope(|scope| {
            let (done, finished) = channel::<()>();
            let worker_cancel = cancel.clone();
            let spawned = std::thread::Builder::new()
                .name("kiri-worker".into())
                .stack_size(STACK_BYTES)
                .spawn_scoped(scope, move || {
                    let r = catch_unwind(AssertUnwindSafe(|| work(&worker_cancel)));
                    let _ = done.send(());
                    r
                });
            let handle = match spawned {
                Ok(h) => h,
                Err(e) => {
                    let payload: Box<dyn Any + Send> =
                        Box::new(format!("cannot start a worker thread: {e}"));
                    return (Err(payload), None);
                }
            };
            let mut signal: Option<PyErr> = None;
            loop {
                match finished.recv_timeout(POLL) {
                    Ok(()) | Err(RecvTimeoutError::Disconnected) => break,
                    Err(RecvTimeoutError::Timeout) => {
                        if signal.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                cancel.0.store(true, Ordering::Relaxed);
                                signal = Some(e);
                            }
                        }
                    }
                }
            }
            (handle.join().unwrap_or_else(Err), signal)
        })
    });
    if let Some(e) = signal {
        return Err(e);
    }
    match outcome {
        Ok(v) => Ok(v),
        Err(payload) if payload.is::<Interrupted>() => {
            Err(PyKeyboardInterrupt::new_err("interrupted"))
        }
        Err(payload) => Err(PyRuntimeError::new_err(format!(
            "internal error in kiri-design (please report it): {}",
            panic_message(payload.as_ref())
        ))),
    }
}
