//! Independent solves on several threads, results in the inputs' order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex, PoisonError};

/// `f(i, &items[i])` for every item on up to `threads` threads, each taking the next item not
/// yet taken (solves differ in length, so a fixed split would leave a core idle); the results
/// come back in the items' order, so what they hold does not depend on which thread ran what.
/// A panic in `f` is passed on.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(usize, &T) -> R + Sync,
) -> Vec<R> {
    parallel_map_reporting(items, threads, f, &mut |_| {})
}

/// [`parallel_map`], calling `done(n)` on the calling thread each time an item is finished
/// (n = how many are finished so far, 1 to `items.len()`), e.g. to move a progress bar while
/// long solves run.
pub fn parallel_map_reporting<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(usize, &T) -> R + Sync,
    done: &mut dyn FnMut(usize),
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new(items.iter().map(|_| None).collect());
    let (tx, rx) = mpsc::channel::<()>();
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            let (tx, next, out, f) = (tx.clone(), &next, &out, &f);
            scope.spawn(move || loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(i) else { break };
                let r = f(i, item);
                out.lock().unwrap_or_else(PoisonError::into_inner)[i] = Some(r);
                // The receiver lives until every worker has ended.
                let _ = tx.send(());
            });
        }
        // Every worker holds a sender; the loop ends when the last one ends (or panics).
        drop(tx);
        for (n, ()) in rx.iter().enumerate() {
            done(n + 1);
        }
    });
    // Every index below `items.len()` was taken once and stored (a panic would have ended
    // the scope above with it).
    out.into_inner()
        .unwrap_or_else(PoisonError::into_inner)
        .into_iter()
        .flatten()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{parallel_map, parallel_map_reporting};

    #[test]
    fn every_item_once_in_order_whatever_the_threads() {
        let items: Vec<u64> = (0..50).collect();
        for threads in [0, 1, 2, 7, 100] {
            let out = parallel_map(&items, threads, |i, &x| {
                // Uneven work, so threads finish out of order.
                std::thread::sleep(std::time::Duration::from_micros((x % 5) * 200));
                (i, x * x)
            });
            let want: Vec<(usize, u64)> = items.iter().map(|&x| (x as usize, x * x)).collect();
            assert_eq!(out, want, "{threads} threads");
        }
        assert!(parallel_map(&[] as &[u8], 2, |_, &x| x).is_empty());
    }

    #[test]
    fn each_finished_item_is_reported_on_the_calling_thread() {
        let items: Vec<u64> = (0..20).collect();
        let caller = std::thread::current().id();
        for threads in [1, 3] {
            let mut seen = Vec::new();
            let out = parallel_map_reporting(&items, threads, |_, &x| x + 1, &mut |n| {
                assert_eq!(std::thread::current().id(), caller);
                seen.push(n);
            });
            assert_eq!(out, (1..=20).collect::<Vec<u64>>());
            assert_eq!(seen, (1..=20).collect::<Vec<usize>>(), "{threads} threads");
        }
    }
}
