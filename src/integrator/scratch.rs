//! Scratch a thread keeps from one batch to the next (queues, lanes, lists),
//! so that a batch does not allocate or zero its working memory afresh.

use std::cell::RefCell;
use std::thread::LocalKey;

/// Runs `f` on the scratch `key` holds for this thread, or on a fresh
/// `T::default()` should the thread's be in use already (a batch started from
/// inside another, which Ember never does) or gone (the thread is exiting).
pub(super) fn with_thread_scratch<T: Default, R>(
    key: &'static LocalKey<RefCell<T>>,
    f: impl FnOnce(&mut T) -> R,
) -> R {
    let mut f = Some(f);
    let reused = key.try_with(|cell| {
        cell.try_borrow_mut()
            .ok()
            .map(|mut scratch| (f.take().expect("runs once"))(&mut scratch))
    });
    match reused {
        Ok(Some(r)) => r,
        _ => (f.take().expect("not run yet"))(&mut T::default()),
    }
}
