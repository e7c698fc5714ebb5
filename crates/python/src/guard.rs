//! The boundary's two nets around native work: a Rust panic becomes `aaria.errors.InternalError`
//! (an `AariaError`, so `except Exception` and `except AariaError` see it) instead of pyo3's
//! `PanicException`, a `BaseException`; and a long call stays interruptible: Ctrl-C raises
//! `KeyboardInterrupt` within [`POLL`] plus one check interval of the work.

use crate::errors::classes;
use pyo3::prelude::*;
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::Duration;

/// How often the waiting thread looks for a signal (Ctrl-C) while interruptible work runs.
const POLL: Duration = Duration::from_millis(50);

/// The message of a caught panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string());
    format!(
        "internal error in Aaria's native code ({text}); this is a bug, please report it with the call that \
         raised it. The object it happened in may be inconsistent: make a new one"
    )
}

/// `aaria.errors.InternalError` for a caught panic.
fn internal_error(payload: &(dyn Any + Send)) -> PyErr {
    classes::InternalError::new_err(panic_message(payload))
}

/// Runs `work` with the GIL released (as `py.detach`); a panic in it is an `InternalError`.
pub(crate) fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(work))).map_err(|payload| internal_error(&*payload))
}

/// Runs `work` in place; a panic in it is an `InternalError` (for work that holds the GIL).
pub(crate) fn caught<T>(work: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|payload| Err(internal_error(&*payload)))
}

/// The result of interruptible work, handed from its thread to the waiting one.
struct Slot<T> {
    value: Mutex<Option<std::thread::Result<T>>>,
    ready: Condvar,
}

/// Runs `work` on a thread of its own with the GIL released, while this thread checks for
/// signals every [`POLL`]: on Ctrl-C (any signal handler that raises) it raises `stop`, waits for
/// `work` to return (which it does at its next look at `stop`), and returns the handler's
/// exception, `KeyboardInterrupt`. A panic in `work` is an `InternalError`.
pub(crate) fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let slot = Slot { value: Mutex::new(None), ready: Condvar::new() };
    std::thread::scope(|scope| {
        scope.spawn(|| {
            let result = catch_unwind(AssertUnwindSafe(|| work(&stop)));
            *slot.value.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
            slot.ready.notify_all();
        });
        let mut interrupt = None;
        loop {
            match wait_for(py, &slot) {
                Some(result) => {
                    return match (interrupt, result) {
                        (Some(err), _) => Err(err),
                        (None, Ok(value)) => Ok(value),
                        (None, Err(payload)) => Err(internal_error(&*payload)),
                    };
                }
                None if interrupt.is_none() => {
                    if let Err(err) = py.check_signals() {
                        stop.store(true, Ordering::Relaxed);
                        interrupt = Some(err);
                    }
                }
                None => {}
            }
        }
    })
}

/// [`interruptible`] when `long` (work that may take longer than about a tenth of a second),
/// else in place of it without the GIL and with a stop flag nobody raises (no thread started).
pub(crate) fn interruptible_if<T: Send>(
    py: Python<'_>,
    long: bool,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    if long { interruptible(py, work) } else { detached(py, || work(&AtomicBool::new(false))) }
}

/// Runs `work`, which owns what it needs, on a thread of its own with the GIL released while
/// this thread checks for signals every [`POLL`]; on Ctrl-C returns the handler's exception at
/// once and leaves the thread to end by itself, its result dropped. For work that cannot look at
/// a stop flag (a third-party parser), whose time its input's size limit bounds. A panic in
/// `work` is an `InternalError`.
pub(crate) fn abandonable<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> T + Send + 'static) -> PyResult<T> {
    let slot = std::sync::Arc::new(Slot { value: Mutex::new(None), ready: Condvar::new() });
    let filled = std::sync::Arc::clone(&slot);
    std::thread::spawn(move || {
        let result = catch_unwind(AssertUnwindSafe(work));
        *filled.value.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
        filled.ready.notify_all();
    });
    loop {
        match wait_for(py, &slot) {
            Some(Ok(value)) => return Ok(value),
            Some(Err(payload)) => return Err(internal_error(&*payload)),
            None => py.check_signals()?,
        }
    }
}

/// The result in `slot`, waiting up to [`POLL`] for it with the GIL released.
fn wait_for<T: Send>(py: Python<'_>, slot: &Slot<T>) -> Option<std::thread::Result<T>> {
    py.detach(|| {
        let guard = slot.value.lock().unwrap_or_else(PoisonError::into_inner);
        let (mut guard, _) =
            slot.ready.wait_timeout_while(guard, POLL, |v| v.is_none()).unwrap_or_else(PoisonError::into_inner);
        guard.take()
    })
}

/// Raises a panic inside [`detached`] (`held_gil = false`) or [`caught`] (`true`), so the tests
/// can see that no panic crosses into Python, whatever bug causes one.
#[pyfunction]
pub(crate) fn _panic_for_tests(py: Python<'_>, message: &str, held_gil: bool) -> PyResult<()> {
    if held_gil { caught(|| panic!("{message}")) } else { detached(py, || panic!("{message}")) }
}
