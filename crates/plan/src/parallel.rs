//! Independent solves on several threads, results in the inputs' order.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

/// `f(i, &items[i])` for every item on up to `threads` threads, each taking the next item not
/// yet taken (solves differ in length, so a fixed split would leave a core idle); the results
/// come back in the items' order, so what they hold does not depend on which thread ran what.
/// A panic in `f` is passed on.
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(usize, &T) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new(items.iter().map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, items.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(i) else { break };
                let r = f(i, item);
                out.lock().unwrap_or_else(PoisonError::into_inner)[i] = Some(r);
            });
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
    use super::parallel_map;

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
}
