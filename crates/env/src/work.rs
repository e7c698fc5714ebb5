//! One dynamics work space per thread, shared by every environment the thread steps: an
//! environment keeps only what it shows between steps (accelerations, efforts, the tool pose),
//! and the buffers the algorithms write during a step (~8 KiB for a 6-joint robot) stay in the
//! thread's cache instead of one copy per environment.

use aaria_dynamics::{Data, LANES, Model};
use aaria_robot::MAX_DOF;
use std::cell::RefCell;

/// What a thread steps a group of environments with, made with the thread's first group: a
/// work space per lane (its robot's modal decomposition, friction, limits, evaluation) and the
/// engine's lane spaces ([`aaria_dynamics::GroupWork`]).
pub(crate) struct GroupWork {
    pub(crate) datas: [Data; LANES],
    pub(crate) engine: aaria_dynamics::GroupWork,
}

/// A work space that serves every generated robot ([`MAX_DOF`] joints) without allocating:
/// steps allocate nothing (a bigger model, a URDF robot, grows it once).
fn reserved() -> Data {
    let mut data = Data::empty();
    data.reserve(MAX_DOF, MAX_DOF);
    data
}

thread_local! {
    static WORK: RefCell<Data> = RefCell::new(reserved());
    static GROUP: RefCell<Option<GroupWork>> = const { RefCell::new(None) };
}

/// Runs `f` with this thread's group work space (made at the thread's first group). Not
/// reentrant.
pub(crate) fn with_group_work<T>(f: impl FnOnce(&mut GroupWork) -> T) -> T {
    GROUP.with_borrow_mut(|work| {
        let work = work.get_or_insert_with(|| GroupWork {
            datas: std::array::from_fn(|_| reserved()),
            engine: aaria_dynamics::GroupWork::default(),
        });
        f(work)
    })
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
