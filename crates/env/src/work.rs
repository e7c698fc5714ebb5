//! One dynamics work space per thread, shared by every environment the thread steps: an
//! environment keeps only what it shows between steps (accelerations, efforts, the tool pose),
//! and the buffers the algorithms write during a step (~8 KiB for a 6-joint robot) stay in the
//! thread's cache instead of one copy per environment.

use aaria_dynamics::{Data, Model};
use std::cell::RefCell;

thread_local! {
    static WORK: RefCell<Data> = RefCell::new(Data::empty());
}

/// Runs `f(owner, work space)` with this thread's work space fitted to `model_of(owner)`
/// ([`Data::fit`]: as new, so nothing depends on what the thread computed before). Not
/// reentrant: `f` must not call it again.
pub(crate) fn with_work<S, T>(
    owner: &mut S,
    model_of: impl Fn(&S) -> &Model,
    f: impl FnOnce(&mut S, &mut Data) -> T,
) -> T {
    WORK.with_borrow_mut(|data| {
        data.fit(model_of(owner));
        f(owner, data)
    })
}
